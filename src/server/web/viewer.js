// The relit browser viewer, an ES module on standard libraries (all served by the binary
// from src/server/web/vendor and gen; nothing is fetched from elsewhere):
//
// - the wire: protobuf-es code generated from proto/ (gen/relit/v1/relit_pb.js, by
//   `npm run generate`), called through Connect's gRPC-Web transport: `Subscribe` opens a
//   session and streams its replies, `Push` sends each pose, `GetSubject` gives the skinned
//   glTF that texture mode draws;
// - the scene: three.js. GLTFLoader reads the subject's .glb, its skeleton skins the mesh,
//   and WebXR (immersive-vr with hand tracking) goes through three.js's XR manager: its
//   per-eye cameras draw the hands and its hand spaces give the joint poses sent to the
//   server. `?xr=emulate` installs Meta's WebXR emulation runtime (IWER: a Quest 3 with
//   tracked hands) for a desktop browser, and for the test that runs this path in CI.
//
// Modes: "texture" (DELIVERY_TEXTURE: the page poses the mesh with the newest pose every
// animation frame and textures it with the newest relit UV map) and "frames" (the server's
// rendered view drawn as a screen quad). Poses come from a scripted motion (relaxed to the
// chosen preset and back) or, in XR, from the tracked hands.
//
// window.relitStats: received (replies with a texture or a frame), displayed (frames drawn),
// errors (failed calls and replies carrying an error), lastError, bytes (images received),
// latencyMs (pose sent to its texture or frame received, p50 and p99 of the last 120),
// ups (updates received per second), fps (frames drawn per second), mode, sessionId, model;
// in XR also xr (a session is running), xrFrames (frames drawn in it), xrViews (views per
// frame), xrViewports (each view's [x, y, width, height] in the XR framebuffer, in pixels),
// xrEyeSeparation (metres between the first two views), xrPushes (poses sent from
// tracked hands), xrReceived (updates received since XR began), xrHands ({side: wrist
// position} of the last pose sent).

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { create } from '@bufbuild/protobuf';
import { createClient, ConnectError } from '@connectrpc/connect';
import { createGrpcWebTransport } from '@connectrpc/connect-web';
import {
  Relit, Side, Delivery, Encoding,
  OpenSessionSchema, FrameSchema, PushRequestSchema, GetSubjectRequestSchema,
} from '/gen/relit/v1/relit_pb.js';

const params = new URLSearchParams(location.search);
const element = (id) => document.getElementById(id);

// The server's bearer token, where it has one: asked for once (a prompt) and kept for this
// tab in sessionStorage, never read from or put in the URL.
let token = sessionStorage.getItem('relit-token');
function askForToken() {
  const answer = window.prompt('This relit server needs its access token:');
  if (answer) sessionStorage.setItem('relit-token', answer);
  token = answer;
  return !!answer;
}

const stats = {
  received: 0, displayed: 0, errors: 0, lastError: '', bytes: 0,
  latencyMs: { p50: 0, p99: 0 }, ups: 0, fps: 0, mode: 'texture', sessionId: '', model: '',
  xr: false, xrFrames: 0, xrViews: 0, xrViewports: [], xrEyeSeparation: 0, xrPushes: 0, xrReceived: 0, xrHands: {},
};
window.relitStats = stats;

function recordError(error) {
  stats.errors++;
  stats.lastError = String(error && error.message ? error.message : error);
  console.error(error);
}

// Poses go out at the rate the session asks for (OpenSession.fps), one call at a time; the
// page draws every animation frame with the newest pose whatever the server's rate.
const PUSH_HZ = Math.min(90, Math.max(1, Number(params.get('hz')) || 30));
const SIDE_OF = { right: Side.RIGHT, left: Side.LEFT };
const NAME_OF = { [Side.RIGHT]: 'right', [Side.LEFT]: 'left' };

// ---------------------------------------------------------------- the wire

const withToken = (next) => async (request) => {
  if (token) request.header.set('authorization', 'Bearer ' + token);
  return next(request);
};
const transport = createGrpcWebTransport({ baseUrl: location.origin, interceptors: [withToken] });
const relit = createClient(Relit, transport);

const vec3 = (v) => ({ x: v.x, y: v.y, z: v.z });
const quat = (q) => ({ x: q.x, y: q.y, z: q.z, w: q.w });
const poseMessage = (position, orientation) => ({ position: vec3(position), orientation: quat(orientation) });
const envmapMessage = (light) =>
  light.uploaded
    ? { source: { case: 'uploadedSha256', value: light.uploaded } }
    : { source: { case: 'preset', value: light.preset } };
const nowUs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1000));

// ---------------------------------------------------------------- the hands

// The subject's rest skeleton, as the server poses it: joint j's world transform is
// parent(j) · rest(j) · local[j], and the wrist (no parent) is placed by the root pose.
class Hand {
  constructor(side, gltf) {
    this.side = side;
    this.root = gltf.scene;
    this.meshes = [];
    gltf.scene.traverse((object) => { if (object.isSkinnedMesh) this.meshes.push(object); });
    if (!this.meshes.length) throw new Error(`the ${side} hand's glTF has no skinned mesh`);
    this.bones = this.meshes[0].skeleton.bones;
    this.parent = this.bones.map((bone) => this.bones.indexOf(bone.parent));
    this.wrist = this.parent.indexOf(-1);
    this.rest = this.bones.map((bone) => ({ position: bone.position.clone(), orientation: bone.quaternion.clone() }));
    this.texture = null;
    this.material = handMaterial();
    for (const mesh of this.meshes) {
      const geometry = mesh.geometry;
      // `_CHART` (the server's per-vertex UV chart bounds); without it (another exporter's
      // mesh) the whole texture is one chart.
      const chart = geometry.getAttribute('_chart')
        || new THREE.Float32BufferAttribute(new Float32Array(4 * geometry.getAttribute('position').count).map((_, i) => (i % 4 < 2 ? 0 : 1)), 4);
      geometry.setAttribute('chart', chart);
      mesh.material = this.material;
      mesh.frustumCulled = false;
    }
    this.root.visible = false;
  }

  // Pose the skeleton: root {position, orientation} (THREE types) and 26 local rotations.
  pose(root, local) {
    this.bones.forEach((bone, j) => {
      const rest = this.rest[j];
      bone.quaternion.copy(rest.orientation).multiply(local[j]);
      bone.position.copy(rest.position);
      if (j === this.wrist) {
        bone.position.applyQuaternion(root.orientation).add(root.position);
        bone.quaternion.premultiply(root.orientation);
      }
    });
  }

  // The newest relit texture (an ImageBitmap, display-referred sRGB, straight alpha).
  setTexture(bitmap) {
    const texture = new THREE.Texture(bitmap);
    texture.flipY = false; // glTF UVs: origin at the top left, as the server writes texels
    texture.colorSpace = THREE.NoColorSpace; // tone-mapped by the server: drawn as it is
    texture.generateMipmaps = false;
    texture.minFilter = THREE.LinearFilter;
    texture.needsUpdate = true;
    if (this.texture) this.texture.dispose();
    this.texture = texture;
    this.material.uniforms.relit.value = texture;
    this.root.visible = true;
  }
}

// Unlit, skinned by three.js's own shader chunks. Lookups stay half a texel inside the
// triangle's UV chart, so bilinear filtering never blends in the neighbouring chart.
function handMaterial() {
  return new THREE.ShaderMaterial({
    uniforms: { relit: { value: null } },
    vertexShader: `
      #include <common>
      #include <skinning_pars_vertex>
      attribute vec4 chart;
      varying vec2 vUv;
      flat varying vec4 vChart;
      void main() {
        #include <skinbase_vertex>
        #include <begin_vertex>
        #include <skinning_vertex>
        #include <project_vertex>
        vUv = uv;
        vChart = chart;
      }`,
    fragmentShader: `
      uniform sampler2D relit;
      varying vec2 vUv;
      flat varying vec4 vChart;
      void main() {
        vec2 half_texel = 0.5 / vec2(textureSize(relit, 0));
        vec2 uv = clamp(vUv, vChart.xy + half_texel, max(vChart.zw - half_texel, vChart.xy + half_texel));
        gl_FragColor = vec4(texture2D(relit, uv).rgb, 1.0);
      }`,
  });
}

// WebXR's 25 hand joints in OpenXR order; OpenXR's palm (joint 0) is not among them and is
// placed midway along the middle metacarpal, with its orientation.
const XR_JOINTS = ['wrist',
  'thumb-metacarpal', 'thumb-phalanx-proximal', 'thumb-phalanx-distal', 'thumb-tip',
  'index-finger-metacarpal', 'index-finger-phalanx-proximal', 'index-finger-phalanx-intermediate', 'index-finger-phalanx-distal', 'index-finger-tip',
  'middle-finger-metacarpal', 'middle-finger-phalanx-proximal', 'middle-finger-phalanx-intermediate', 'middle-finger-phalanx-distal', 'middle-finger-tip',
  'ring-finger-metacarpal', 'ring-finger-phalanx-proximal', 'ring-finger-phalanx-intermediate', 'ring-finger-phalanx-distal', 'ring-finger-tip',
  'pinky-finger-metacarpal', 'pinky-finger-phalanx-proximal', 'pinky-finger-phalanx-intermediate', 'pinky-finger-phalanx-distal', 'pinky-finger-tip'];

// The 26 OpenXR joint poses of a three.js XR hand (its `joints` groups, which the XR manager
// updates from XRHand every frame), or null while any joint is untracked.
function openxrJoints(xrHand) {
  const joints = [];
  for (const name of XR_JOINTS) {
    const joint = xrHand.joints[name];
    if (!joint || !joint.visible) return null;
    joints.push({ position: joint.position.clone(), orientation: joint.quaternion.clone() });
  }
  const [metacarpal, proximal] = [joints[10], joints[11]];
  const palm = { position: metacarpal.position.clone().lerp(proximal.position, 0.5), orientation: metacarpal.orientation.clone() };
  return [palm, ...joints];
}

// Root and local rotations from joint world poses, as the server derives them, to pose the
// drawn mesh from tracked joints.
function poseFromJoints(hand, joints) {
  const world = joints.map((j) => j.orientation.clone().normalize());
  const rest = hand.rest[hand.wrist];
  const rootOrientation = world[hand.wrist].clone().multiply(rest.orientation.clone().invert()).normalize();
  const rootPosition = joints[hand.wrist].position.clone().sub(rest.position.clone().applyQuaternion(rootOrientation));
  const local = world.map((q, j) => {
    if (hand.parent[j] === -1) return new THREE.Quaternion();
    const parentWorld = world[hand.parent[j]].clone().invert();
    return hand.rest[j].orientation.clone().invert().multiply(parentWorld.multiply(q)).normalize();
  });
  return { root: { position: rootPosition, orientation: rootOrientation }, local };
}

// ---------------------------------------------------------------- the viewer

async function main() {
  const authorised = () => (token ? { authorization: 'Bearer ' + token } : {});
  let response = await fetch('/scene.json', { headers: authorised() });
  while (response.status === 401 && askForToken()) response = await fetch('/scene.json', { headers: authorised() });
  const scene = await response.json();
  for (const name of scene.envmaps) element('envmap').add(new Option(name, name));
  for (const name of Object.keys(scene.presets.right)) element('preset').add(new Option(name, name));
  element('preset').value = 'fist';
  for (const name of scene.knob_presets) element('knobs').add(new Option(name, name));
  element('knobs').value = 'fast';
  if (params.get('mode')) element('mode').value = params.get('mode');
  if (params.get('hands')) element('hands').value = params.get('hands');

  const canvas = element('view');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
  renderer.setClearColor(0x141419, 1);
  renderer.xr.enabled = true;
  renderer.xr.setReferenceSpaceType('local');
  const world = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera();

  // The server's frame, drawn over the whole view (frames mode).
  const frameQuad = new THREE.Mesh(
    new THREE.PlaneGeometry(2, 2),
    new THREE.ShaderMaterial({
      uniforms: { frame: { value: null } },
      vertexShader: 'varying vec2 vUv; void main() { vUv = vec2(uv.x, 1.0 - uv.y); gl_Position = vec4(position.xy, 0.0, 1.0); }',
      fragmentShader: 'uniform sampler2D frame; varying vec2 vUv; void main() { gl_FragColor = texture2D(frame, vUv); }',
      transparent: true, depthTest: false, depthWrite: false,
    }),
  );
  frameQuad.frustumCulled = false;
  frameQuad.visible = false;
  world.add(frameQuad);

  // The subject's hands, as the textures map onto them.
  const asset = await relit.getSubject(create(GetSubjectRequestSchema, { subject: scene.subject }));
  const loader = new GLTFLoader();
  const hands = {};
  for (const handAsset of asset.hands) {
    const side = NAME_OF[handAsset.side];
    const glb = handAsset.glb;
    const gltf = await loader.parseAsync(glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength), '');
    hands[side] = new Hand(side, gltf);
    world.add(hands[side].root);
  }

  let session = null; // { id, abort, inflight, layout, light, lightChanged }
  // The light the user chose (a preset or an upload's sha256), kept when a session reopens
  // for other hands, knobs or mode; null: the envmap selector's preset.
  let chosenLight = null;
  function setLight(light) {
    chosenLight = light;
    if (session) { session.light = light; session.lightChanged = true; }
  }
  const latencies = [];
  let seq = 0n;

  async function openSession() {
    if (session) session.abort.abort();
    const layout = scene.layouts[element('hands').value] || scene.layouts.right;
    const mode = element('mode').value;
    stats.mode = mode;
    frameQuad.visible = false;
    for (const hand of Object.values(hands)) hand.root.visible = false;
    const light = chosenLight || { preset: element('envmap').value };
    const view = layout.view;
    const open = create(OpenSessionSchema, {
      hands: layout.hands.map((h) => SIDE_OF[h.side]),
      tier: 'lite',
      knobs: { preset: element('knobs').value },
      views: [{
        pose: { position: { x: view.position[0], y: view.position[1], z: view.position[2] }, orientation: { x: view.orientation[0], y: view.orientation[1], z: view.orientation[2], w: view.orientation[3] } },
        fov: { angleLeft: view.fov.left, angleRight: view.fov.right, angleUp: view.fov.up, angleDown: view.fov.down },
        width: view.width, height: view.height,
      }],
      encoding: Encoding.PNG,
      envmap: envmapMessage(light),
      model: params.get('model') || '',
      fps: PUSH_HZ,
      delivery: mode === 'texture' ? Delivery.TEXTURE : Delivery.FRAMES,
    });
    const current = { id: '', abort: new AbortController(), inflight: false, layout, light, lightChanged: false };
    session = current;
    try {
      const replies = relit.subscribe(open, {
        signal: current.abort.signal,
        onHeader: (headers) => { current.id = headers.get('relit-session') || ''; stats.sessionId = current.id; },
      });
      for await (const reply of replies) await onReply(reply);
      if (session === current) throw new Error('the session ended');
    } catch (error) {
      const aborted = current.abort.signal.aborted || (error instanceof ConnectError && error.name === 'AbortError');
      if (!aborted) {
        recordError(error);
        if (session === current) setTimeout(openSession, 1000);
      }
    }
  }

  const decode = (bytes) =>
    createImageBitmap(new Blob([bytes], { type: 'image/png' }), { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });

  async function onReply(reply) {
    if (reply.error) { recordError(`${reply.error.code} ${reply.error.field}: ${reply.error.message}`); return; }
    stats.model = reply.model;
    if (reply.clientTimeUs) {
      latencies.push(Number(nowUs() - reply.clientTimeUs) / 1000);
      if (latencies.length > 120) latencies.shift();
      const sorted = [...latencies].sort((a, b) => a - b);
      stats.latencyMs = { p50: sorted[Math.floor(sorted.length * 0.5)], p99: sorted[Math.min(sorted.length - 1, Math.floor(sorted.length * 0.99))] };
    }
    try {
      for (const texture of reply.textures) {
        const hand = hands[NAME_OF[texture.side]];
        stats.bytes += texture.image.length;
        if (hand) hand.setTexture(await decode(texture.image));
      }
      if (reply.views.length) {
        stats.bytes += reply.views[0].image.length;
        const texture = new THREE.Texture(await decode(reply.views[0].image));
        texture.colorSpace = THREE.NoColorSpace;
        texture.generateMipmaps = false;
        texture.minFilter = THREE.LinearFilter;
        texture.needsUpdate = true;
        const old = frameQuad.material.uniforms.frame.value;
        if (old) old.dispose();
        frameQuad.material.uniforms.frame.value = texture;
        frameQuad.visible = element('mode').value === 'frames';
      }
      if (reply.textures.length || reply.views.length) {
        stats.received++;
        if (stats.xr) stats.xrReceived++;
      }
    } catch (error) { recordError(error); }
  }

  // The hands' poses now from the scripted motion: relaxed to the chosen preset and back.
  function scriptedHands(t) {
    const layout = session ? session.layout : scene.layouts.right;
    const target = element('preset').value;
    const k = 0.5 - 0.5 * Math.cos(t / 2000 * Math.PI);
    const q = (a) => new THREE.Quaternion(a[0], a[1], a[2], a[3]);
    return layout.hands.map((h) => {
      const relaxed = scene.presets[h.side].relaxed, to = scene.presets[h.side][target];
      return {
        side: h.side,
        root: { position: new THREE.Vector3(...h.position), orientation: q(h.orientation) },
        local: relaxed.map((r, j) => new THREE.Quaternion().slerpQuaternions(q(r), q(to[j]), k)),
      };
    });
  }

  let lastPush = 0;
  // hands: [{side, root, local} or {side, joints}]; viewPose: {position, orientation} or null.
  async function push(handPoses, viewPose) {
    const current = session;
    const now = performance.now();
    if (!current || !current.id || current.inflight || now - lastPush < 1000 / PUSH_HZ - 1) return;
    lastPush = now;
    current.inflight = true;
    const frame = create(FrameSchema, {
      seq: ++seq,
      clientTimeUs: nowUs(),
      hands: handPoses.map((h) => (h.joints
        ? { side: SIDE_OF[h.side], openxr: h.joints.map((j) => poseMessage(j.position, j.orientation)) }
        : { side: SIDE_OF[h.side], root: poseMessage(h.root.position, h.root.orientation), local: h.local.map(quat) })),
      viewPoses: viewPose ? [poseMessage(viewPose.position, viewPose.orientation)] : [],
      envmap: current.lightChanged ? envmapMessage(current.light) : undefined,
    });
    current.lightChanged = false;
    try {
      await relit.push(create(PushRequestSchema, { session: current.id, frame }));
      if (stats.xr && handPoses.some((h) => h.joints)) stats.xrPushes++;
    } catch (error) { recordError(error); }
    current.inflight = false;
  }

  // Per-second rates for the overlay.
  let last = { t: performance.now(), received: 0, displayed: 0 };
  setInterval(() => {
    const now = performance.now(), seconds = (now - last.t) / 1000;
    stats.ups = (stats.received - last.received) / seconds;
    stats.fps = (stats.displayed - last.displayed) / seconds;
    last = { t: now, received: stats.received, displayed: stats.displayed };
    element('stats').textContent =
      `${stats.mode} · ${stats.model || '…'}${stats.xr ? ' · XR' : ''}\nupdates ${stats.ups.toFixed(1)}/s · drawn ${stats.fps.toFixed(0)}/s\n` +
      `pose→${stats.mode === 'texture' ? 'texture' : 'frame'} p50 ${stats.latencyMs.p50.toFixed(0)} ms · p99 ${stats.latencyMs.p99.toFixed(0)} ms\n` +
      `received ${(stats.bytes / 1024).toFixed(0)} KiB · errors ${stats.errors}` + (stats.lastError ? `\n${stats.lastError}` : '');
  }, 1000);

  // The page's own view: the layout's camera (an OpenXR view: pose and asymmetric fov).
  function placeCamera(view) {
    const near = 0.01, far = 10;
    camera.position.fromArray(view.position);
    camera.quaternion.fromArray(view.orientation);
    camera.updateMatrixWorld();
    camera.projectionMatrix.makePerspective(
      Math.tan(view.fov.left) * near, Math.tan(view.fov.right) * near,
      Math.tan(view.fov.up) * near, Math.tan(view.fov.down) * near, near, far);
    camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
  }

  // Three.js's hand spaces (joint groups it updates from XRHand each XR frame), by handedness.
  const xrHands = {};
  for (const index of [0, 1]) {
    const xrHand = renderer.xr.getHand(index);
    xrHand.addEventListener('connected', (event) => { if (event.data.hand) xrHands[event.data.handedness] = xrHand; });
    xrHand.addEventListener('disconnected', (event) => { if (xrHands[event.data.handedness] === xrHand) delete xrHands[event.data.handedness]; });
    world.add(xrHand);
  }

  function xrFrame(frame) {
    const xrCamera = renderer.xr.getCamera();
    const viewer = frame.getViewerPose(renderer.xr.getReferenceSpace());
    const tracked = [];
    for (const [side, xrHand] of Object.entries(xrHands)) {
      const hand = hands[side];
      const joints = openxrJoints(xrHand);
      if (!hand || !joints || !session || !session.layout.hands.some((h) => h.side === side)) continue;
      const { root, local } = poseFromJoints(hand, joints);
      hand.pose(root, local);
      tracked.push({ side, joints });
      stats.xrHands[side] = joints[1].position.toArray();
    }
    if (viewer && tracked.length) {
      const t = viewer.transform;
      push(tracked, { position: t.position, orientation: t.orientation });
    }
    stats.xrViews = xrCamera.cameras.length;
    stats.xrViewports = xrCamera.cameras.map((c) => c.viewport.toArray());
    if (xrCamera.cameras.length >= 2) stats.xrEyeSeparation = xrCamera.cameras[0].position.distanceTo(xrCamera.cameras[1].position);
    stats.xrFrames++;
  }

  renderer.setAnimationLoop((t, frame) => {
    if (frame) {
      xrFrame(frame);
    } else {
      const poses = scriptedHands(t);
      push(poses, null);
      for (const p of poses) if (hands[p.side]) hands[p.side].pose(p.root, p.local);
      placeCamera((session ? session.layout : scene.layouts.right).view);
    }
    const framesMode = element('mode').value === 'frames';
    for (const hand of Object.values(hands)) if (framesMode) hand.root.visible = false;
    renderer.render(world, camera);
    stats.displayed++;
  });

  // WebXR: an immersive session with hand tracking, through three.js's XR manager. XR draws
  // the hands itself, so a frames session reopens as a texture session for every hand.
  async function enterXR() {
    const xrSession = await navigator.xr.requestSession('immersive-vr', { requiredFeatures: ['hand-tracking'] });
    xrSession.addEventListener('end', () => { stats.xr = false; });
    await renderer.xr.setSession(xrSession);
    stats.xr = true;
    element('mode').value = 'texture';
    if (hands.left && hands.right) element('hands').value = 'both';
    openSession();
  }
  if (params.get('xr') === 'emulate') {
    const { XRDevice, metaQuest3 } = await import('/vendor/iwer.js');
    const device = new XRDevice(metaQuest3);
    device.installRuntime({ forceInstall: true });
    device.primaryInputMode = 'hand';
    device.stereoEnabled = true; // both eyes side by side on the canvas, as a headset draws them
    // The hands 12 cm either side of the head's axis (the runtime holds them wider, at the
    // edge of each eye's view).
    device.hands.right.position.x = 0.12;
    device.hands.left.position.x = -0.12;
    window.relitXRDevice = device;
  }
  if (navigator.xr && (await navigator.xr.isSessionSupported('immersive-vr').catch(() => false))) {
    element('xr').disabled = false;
    element('xr').onclick = () => enterXR().catch(recordError);
  }

  for (const id of ['mode', 'hands', 'knobs']) element(id).onchange = openSession;
  // The motion's target pose ('preset') is read every animation frame (scriptedHands).
  element('envmap').onchange = () => setLight({ preset: element('envmap').value });
  element('file').onchange = async () => {
    const file = element('file').files[0];
    if (!file) return;
    const extension = file.name.split('.').pop().toLowerCase();
    try {
      // x-relit-upload: a header no cross-site form can send (the server refuses the upload
      // without it).
      const headers = { 'x-relit-upload': '1', ...authorised() };
      const reply = await fetch('/envmap/' + extension, { method: 'POST', body: await file.arrayBuffer(), headers });
      const body = await reply.json();
      if (!reply.ok) throw new Error(body.error);
      setLight({ uploaded: body.sha256 });
    } catch (error) { recordError(error); }
  };
  openSession();
}

main().catch(recordError);
