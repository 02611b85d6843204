// The relit browser viewer. It talks to the service over gRPC-Web on the port that served
// it: `Subscribe` opens a session and streams its replies, `Push` sends each pose, and
// `GetSubject` gives the skinned glTF that texture mode draws. Everything here is this
// project's own code: a protobuf codec for the few messages it uses, gRPC-Web framing, a
// glTF (.glb) reader, and a WebGL2 draw that skins the mesh in the vertex shader.
//
// Modes: "texture" (DELIVERY_TEXTURE: the page skins the mesh with the newest pose every
// animation frame and textures it with the newest relit UV map) and "frames" (the server's
// rendered view drawn as a sprite). Poses come from a scripted motion (relaxed to the chosen
// preset and back) or, in an immersive WebXR session with hand tracking, from XRHand.
//
// window.relitStats: received (replies with a texture or a frame), displayed (frames drawn),
// errors (failed calls and replies carrying an error), lastError, bytes (payload received),
// latencyMs (pose sent to its texture or frame received, p50 and p99 of the last 120),
// ups (updates received per second), fps (frames drawn per second), mode, sessionId.

'use strict';

const params = new URLSearchParams(location.search);
// The server's bearer token, where it has one: asked for once (a prompt) and kept for this
// tab in sessionStorage, never read from or put in the URL.
let token = sessionStorage.getItem('relit-token');
function askToken() {
  const t = window.prompt('This relit server needs its access token:');
  if (t) sessionStorage.setItem('relit-token', t);
  token = t;
  return !!t;
}
const stats = {
  received: 0, displayed: 0, errors: 0, lastError: '', bytes: 0,
  latencyMs: { p50: 0, p99: 0 }, ups: 0, fps: 0, mode: 'texture', sessionId: '', model: '', xr: false,
};
window.relitStats = stats;

// ---------------------------------------------------------------- protobuf (proto3) codec

class Writer {
  constructor() { this.b = []; }
  varint(v) {
    // Non-negative integers up to 2^53.
    while (v >= 0x80) { this.b.push((v % 0x80) | 0x80); v = Math.floor(v / 0x80); }
    this.b.push(v);
  }
  tag(f, wt) { this.varint(f * 8 + wt); }
  uint(f, v) { if (v) { this.tag(f, 0); this.varint(v); } }
  bool(f, v) { if (v) { this.tag(f, 0); this.varint(1); } }
  float(f, v) {
    this.tag(f, 5);
    const d = new DataView(new ArrayBuffer(4));
    d.setFloat32(0, v, true);
    for (let i = 0; i < 4; i++) this.b.push(d.getUint8(i));
  }
  bytes(f, u8) { this.tag(f, 2); this.varint(u8.length); for (const x of u8) this.b.push(x); }
  str(f, s) { if (s) this.bytes(f, new TextEncoder().encode(s)); }
  msg(f, w) { this.bytes(f, w.finish()); }
  finish() { return Uint8Array.from(this.b); }
}

// Calls `on(field, wireType, reader)` for each field; the handler reads the value with
// reader.varint() / .bytes() / .float() / .double() / .str(), or leaves it to be skipped.
function readFields(u8, on) {
  const r = {
    p: 0,
    varint() {
      let v = 0, m = 1, b;
      do { b = u8[this.p++]; v += (b & 0x7f) * m; m *= 128; } while (b & 0x80);
      return v;
    },
    bytes() { const n = this.varint(); const out = u8.subarray(this.p, this.p + n); this.p += n; return out; },
    float() { const v = new DataView(u8.buffer, u8.byteOffset + this.p, 4).getFloat32(0, true); this.p += 4; return v; },
    double() { const v = new DataView(u8.buffer, u8.byteOffset + this.p, 8).getFloat64(0, true); this.p += 8; return v; },
    str() { return new TextDecoder().decode(this.bytes()); },
  };
  while (r.p < u8.length) {
    const tag = r.varint();
    const f = Math.floor(tag / 8), wt = tag & 7;
    const start = r.p;
    on(f, wt, r);
    if (r.p === start) {
      if (wt === 0) r.varint(); else if (wt === 1) r.p += 8; else if (wt === 2) r.bytes(); else if (wt === 5) r.p += 4;
      else throw new Error('protobuf: wire type ' + wt);
    }
  }
}

const SIDE = { right: 1, left: 2 };
// Poses go out at the rate the session asks for (OpenSession.fps), one call at a time; the
// page draws every animation frame with the newest pose whatever the server's rate.
const PUSH_HZ = Math.min(90, Math.max(1, Number(params.get('hz')) || 30));
const ENCODING_PNG = 1, DELIVERY_FRAMES = 1, DELIVERY_TEXTURE = 2;

function vec3Msg(v) { const w = new Writer(); w.float(1, v[0]); w.float(2, v[1]); w.float(3, v[2]); return w; }
function quatMsg(q) { const w = new Writer(); w.float(1, q[0]); w.float(2, q[1]); w.float(3, q[2]); w.float(4, q[3]); return w; }
function poseMsg(p, q) { const w = new Writer(); w.msg(1, vec3Msg(p)); w.msg(2, quatMsg(q)); return w; }

function envmapMsg(env) {
  const w = new Writer();
  if (env.uploaded) w.str(4, env.uploaded); else w.str(1, env.preset);
  return w;
}

function openMsg(o) {
  const w = new Writer();
  for (const h of o.hands) { w.tag(2, 0); w.varint(SIDE[h]); }
  w.str(3, 'lite');
  const k = new Writer();
  k.str(6, o.knobs);
  w.msg(4, k);
  const v = new Writer();
  v.msg(1, poseMsg(o.view.position, o.view.orientation));
  const fov = new Writer();
  fov.float(1, o.view.fov.left); fov.float(2, o.view.fov.right); fov.float(3, o.view.fov.up); fov.float(4, o.view.fov.down);
  v.msg(2, fov);
  v.uint(3, o.view.width); v.uint(4, o.view.height);
  w.msg(5, v);
  w.uint(6, ENCODING_PNG);
  w.msg(8, envmapMsg(o.envmap));
  w.str(10, o.model);
  w.float(11, o.fps);
  w.uint(12, o.delivery);
  return w;
}

// hands: [{side, root: {position, orientation}, local: [26 quats]} or {side, openxr: [26 {position, orientation}]}]
function frameMsg(seq, hands, viewPose, env) {
  const w = new Writer();
  w.uint(1, seq);
  w.uint(2, Math.round((performance.timeOrigin + performance.now()) * 1000));
  for (const h of hands) {
    const hp = new Writer();
    hp.uint(1, SIDE[h.side]);
    if (h.openxr) {
      for (const j of h.openxr) hp.msg(4, poseMsg(j.position, j.orientation));
    } else {
      hp.msg(2, poseMsg(h.root.position, h.root.orientation));
      for (const q of h.local) hp.msg(3, quatMsg(q));
    }
    w.msg(3, hp);
  }
  if (viewPose) w.msg(4, poseMsg(viewPose.position, viewPose.orientation));
  if (env) w.msg(5, envmapMsg(env));
  return w;
}

function decodeReply(u8) {
  const out = { seq: 0, clientTimeUs: 0, views: [], textures: [], error: null, model: '' };
  readFields(u8, (f, wt, r) => {
    if (f === 1) out.seq = r.varint();
    else if (f === 2) out.clientTimeUs = r.varint();
    else if (f === 3) {
      const v = {};
      readFields(r.bytes(), (g, _, s) => { if (g === 2) v.width = s.varint(); else if (g === 3) v.height = s.varint(); else if (g === 4) v.image = s.bytes(); });
      out.views.push(v);
    } else if (f === 5) out.model = r.str();
    else if (f === 10) {
      const e = {};
      readFields(r.bytes(), (g, _, s) => { if (g === 1) e.code = s.str(); else if (g === 2) e.field = s.str(); else if (g === 3) e.message = s.str(); });
      out.error = e;
    } else if (f === 11) {
      const t = {};
      readFields(r.bytes(), (g, _, s) => {
        if (g === 1) t.side = s.varint(); else if (g === 3) t.width = s.varint(); else if (g === 4) t.height = s.varint();
        else if (g === 5) t.image = s.bytes(); else if (g === 8) t.seq = s.varint();
      });
      out.textures.push(t);
    }
  });
  return out;
}

// ---------------------------------------------------------------- gRPC-Web

function headers() {
  const h = { 'content-type': 'application/grpc-web+proto', 'x-grpc-web': '1' };
  if (token) h.authorization = 'Bearer ' + token;
  return h;
}

function grpcFrame(u8) {
  const out = new Uint8Array(5 + u8.length);
  new DataView(out.buffer).setUint32(1, u8.length, false);
  out.set(u8, 5);
  return out;
}

class GrpcError extends Error {}

function checkStatus(text) {
  const m = /grpc-status:\s*(\d+)/i.exec(text);
  if (m && m[1] !== '0') {
    const msg = /grpc-message:\s*(.*)/i.exec(text);
    throw new GrpcError('gRPC status ' + m[1] + ': ' + decodeURIComponent(msg ? msg[1].trim() : ''));
  }
}

// Yields each message of a gRPC-Web response; throws on a non-zero grpc-status.
async function* grpcMessages(resp) {
  if (resp.headers.get('grpc-status')) checkStatus('grpc-status:' + resp.headers.get('grpc-status') + '\r\ngrpc-message:' + (resp.headers.get('grpc-message') || ''));
  if (!resp.ok) throw new GrpcError('HTTP ' + resp.status);
  const reader = resp.body.getReader();
  let buf = new Uint8Array(0);
  for (;;) {
    while (buf.length >= 5) {
      const n = new DataView(buf.buffer, buf.byteOffset).getUint32(1, false);
      if (buf.length < 5 + n) break;
      const flag = buf[0], body = buf.slice(5, 5 + n);
      buf = buf.slice(5 + n);
      if (flag & 0x80) { checkStatus(new TextDecoder().decode(body)); return; }
      stats.bytes += n + 5;
      yield body;
    }
    const { value, done } = await reader.read();
    if (done) return;
    const next = new Uint8Array(buf.length + value.length);
    next.set(buf); next.set(value, buf.length);
    buf = next;
  }
}

async function unary(service, method, u8) {
  const resp = await fetch('/' + service + '/' + method, { method: 'POST', headers: headers(), body: grpcFrame(u8) });
  for await (const m of grpcMessages(resp)) return m;
  throw new GrpcError(method + ': no reply');
}

// ---------------------------------------------------------------- maths (column-major mat4)

function qmul(a, b) {
  return [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];
}
function qinv(q) { return [-q[0], -q[1], -q[2], q[3]]; }
function qnorm(q) { const n = Math.hypot(q[0], q[1], q[2], q[3]) || 1; return q.map((x) => x / n); }
function slerp(a, b, t) {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) { b = b.map((x) => -x); d = -d; }
  if (d > 0.9995) return qnorm(a.map((x, i) => x + t * (b[i] - x)));
  const th = Math.acos(d), s = Math.sin(th);
  const wa = Math.sin((1 - t) * th) / s, wb = Math.sin(t * th) / s;
  return a.map((x, i) => wa * x + wb * b[i]);
}
function qrot(q, v) {
  const p = qmul(qmul(q, [v[0], v[1], v[2], 0]), qinv(q));
  return [p[0], p[1], p[2]];
}
function mat(q, t) {
  const [x, y, z, w] = q;
  return new Float32Array([
    1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
    2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
    2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
    t[0], t[1], t[2], 1,
  ]);
}
function mmul(a, b) {
  const o = new Float32Array(16);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
    o[c * 4 + r] = s;
  }
  return o;
}
// Inverse of a rigid transform (rotation + translation).
function rigidInverse(m) {
  const o = new Float32Array(16);
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) o[c * 4 + r] = m[r * 4 + c];
  for (let r = 0; r < 3; r++) o[12 + r] = -(o[r] * m[12] + o[4 + r] * m[13] + o[8 + r] * m[14]);
  o[15] = 1;
  return o;
}
// OpenXR-style asymmetric frustum (angles in radians), GL clip space.
function projection(fov, near, far) {
  const l = Math.tan(fov.left) * near, r = Math.tan(fov.right) * near;
  const t = Math.tan(fov.up) * near, b = Math.tan(fov.down) * near;
  return new Float32Array([
    2 * near / (r - l), 0, 0, 0,
    0, 2 * near / (t - b), 0, 0,
    (r + l) / (r - l), (t + b) / (t - b), -(far + near) / (far - near), -1,
    0, 0, -2 * far * near / (far - near), 0,
  ]);
}

// ---------------------------------------------------------------- glTF

function readGlb(u8) {
  const d = new DataView(u8.buffer, u8.byteOffset, u8.byteLength);
  if (d.getUint32(0, true) !== 0x46546c67) throw new Error('not a .glb');
  const jlen = d.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(u8.subarray(20, 20 + jlen)));
  const boff = 20 + jlen;
  const bin = u8.subarray(boff + 8, boff + 8 + d.getUint32(boff, true));
  const accessor = (i) => {
    const a = json.accessors[i], v = json.bufferViews[a.bufferView];
    const n = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 }[a.type] * a.count;
    const off = bin.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0);
    const T = { 5126: Float32Array, 5123: Uint16Array, 5125: Uint32Array, 5121: Uint8Array }[a.componentType];
    return new T(bin.buffer.slice(off, off + n * T.BYTES_PER_ELEMENT));
  };
  const prims = json.meshes[0].primitives;
  const at = prims[0].attributes;
  const indices = [];
  for (const p of prims) indices.push(...accessor(p.indices));
  const skin = json.skins[0];
  const joints = skin.joints.map((n) => json.nodes[n]);
  const parent = joints.map(() => -1);
  skin.joints.forEach((n, j) => (json.nodes[n].children || []).forEach((c) => { parent[skin.joints.indexOf(c)] = j; }));
  return {
    position: accessor(at.POSITION), uv: accessor(at.TEXCOORD_0),
    joints: accessor(at.JOINTS_0), weights: accessor(at.WEIGHTS_0), indices: new Uint32Array(indices),
    chart: at._CHART !== undefined ? accessor(at._CHART) : null,
    ibm: accessor(skin.inverseBindMatrices),
    rest: joints.map((n) => ({ t: n.translation || [0, 0, 0], q: n.rotation || [0, 0, 0, 1] })),
    parent,
  };
}

// Joint world transforms of a pose (root + local deltas), as the server's forward kinematics:
// joint j = parent(j) · rest_local(j) · local[j]; the wrist (no parent) after the root.
function jointWorld(hand, root, local) {
  const n = hand.rest.length, g = new Array(n);
  const order = [...Array(n).keys()].filter((j) => hand.parent[j] === -1).concat([...Array(n).keys()].filter((j) => hand.parent[j] !== -1));
  for (const j of order) {
    const m = mat(qmul(hand.rest[j].q, local[j]), hand.rest[j].t);
    g[j] = hand.parent[j] === -1 ? mmul(mat(root.orientation, root.position), m) : mmul(g[hand.parent[j]], m);
  }
  return g;
}

// OpenXR's 26 joints from XRHand's 25 (no palm: it is placed midway along the middle
// metacarpal, with its orientation), then root + local as the server derives them.
const XR_JOINTS = ['wrist',
  'thumb-metacarpal', 'thumb-phalanx-proximal', 'thumb-phalanx-distal', 'thumb-tip',
  'index-finger-metacarpal', 'index-finger-phalanx-proximal', 'index-finger-phalanx-intermediate', 'index-finger-phalanx-distal', 'index-finger-tip',
  'middle-finger-metacarpal', 'middle-finger-phalanx-proximal', 'middle-finger-phalanx-intermediate', 'middle-finger-phalanx-distal', 'middle-finger-tip',
  'ring-finger-metacarpal', 'ring-finger-phalanx-proximal', 'ring-finger-phalanx-intermediate', 'ring-finger-phalanx-distal', 'ring-finger-tip',
  'pinky-finger-metacarpal', 'pinky-finger-phalanx-proximal', 'pinky-finger-phalanx-intermediate', 'pinky-finger-phalanx-distal', 'pinky-finger-tip'];

function openxrFromXRHand(frame, xrHand, space) {
  const poses = [];
  for (const name of XR_JOINTS) {
    const p = frame.getJointPose(xrHand.get(name), space);
    if (!p) return null;
    const t = p.transform;
    poses.push({ position: [t.position.x, t.position.y, t.position.z], orientation: [t.orientation.x, t.orientation.y, t.orientation.z, t.orientation.w] });
  }
  const meta = poses[10], prox = poses[11];
  const palm = { position: meta.position.map((x, i) => 0.5 * (x + prox.position[i])), orientation: meta.orientation };
  return [palm, ...poses];
}

function poseFromOpenxr(hand, xr) {
  const wrist = hand.parent.indexOf(-1);
  const rot = xr.map((p) => qnorm(p.orientation));
  const rootQ = qnorm(qmul(rot[wrist], qinv(hand.rest[wrist].q)));
  const rp = qrot(rootQ, hand.rest[wrist].t);
  const root = { orientation: rootQ, position: xr[wrist].position.map((x, i) => x - rp[i]) };
  const local = rot.map((q, j) => (hand.parent[j] === -1 ? [0, 0, 0, 1] : qnorm(qmul(qinv(hand.rest[j].q), qmul(qinv(rot[hand.parent[j]]), q)))));
  return { root, local };
}

// ---------------------------------------------------------------- WebGL2

const VS = `#version 300 es
in vec3 pos; in vec2 uv; in uvec4 joints; in vec4 weights; in vec4 chart;
uniform mat4 J[26]; uniform mat4 viewProj;
out vec2 vuv; flat out vec4 vchart;
void main() {
  mat4 s = weights.x * J[joints.x] + weights.y * J[joints.y] + weights.z * J[joints.z] + weights.w * J[joints.w];
  gl_Position = viewProj * s * vec4(pos, 1.0);
  vuv = uv;
  vchart = chart;
}`;
// The texture is display-referred sRGB already (tone-mapped by the server): drawn unlit.
// Lookups stay half a texel inside the triangle's UV chart (the glTF's _CHART), so bilinear
// filtering never blends in the neighbouring chart.
const FS = `#version 300 es
precision highp float;
uniform sampler2D tex; in vec2 vuv; flat in vec4 vchart; out vec4 o;
void main() {
  vec2 h = 0.5 / vec2(textureSize(tex, 0));
  vec2 uv = clamp(vuv, vchart.xy + h, max(vchart.zw - h, vchart.xy + h));
  o = vec4(texture(tex, uv).rgb, 1.0);
}`;
const SPRITE_VS = `#version 300 es
in vec2 p; out vec2 vuv;
void main() { vuv = vec2(0.5 * p.x + 0.5, 0.5 - 0.5 * p.y); gl_Position = vec4(p, 0.0, 1.0); }`;
const SPRITE_FS = `#version 300 es
precision mediump float;
uniform sampler2D tex; in vec2 vuv; out vec4 o;
void main() { o = texture(tex, vuv); }`;

function program(gl, vs, fs) {
  const p = gl.createProgram();
  for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    gl.attachShader(p, s);
  }
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
  return p;
}

function texture(gl) {
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array([128, 128, 128, 255]));
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return t;
}

function meshBuffers(gl, prog, hand) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const attr = (name, data, size, int) => {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    const loc = gl.getAttribLocation(prog, name);
    gl.enableVertexAttribArray(loc);
    if (int) gl.vertexAttribIPointer(loc, size, gl.UNSIGNED_SHORT, 0, 0);
    else gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
  };
  attr('pos', hand.position, 3);
  attr('uv', hand.uv, 2);
  attr('joints', hand.joints, 4, true);
  attr('weights', hand.weights, 4);
  // Without chart bounds (another exporter's mesh), the whole texture is one chart.
  const n = hand.position.length / 3;
  attr('chart', hand.chart || new Float32Array(4 * n).map((_, i) => (i % 4 < 2 ? 0 : 1)), 4);
  const ib = gl.createBuffer();
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, hand.indices, gl.STATIC_DRAW);
  gl.bindVertexArray(null);
  return { vao, count: hand.indices.length };
}

// ---------------------------------------------------------------- the viewer

const $ = (id) => document.getElementById(id);

function fail(e) {
  stats.errors++;
  stats.lastError = String(e && e.message ? e.message : e);
  console.error(e);
}

async function main() {
  let r = await fetch('/scene.json', { headers: token ? { authorization: 'Bearer ' + token } : {} });
  while (r.status === 401 && askToken()) {
    r = await fetch('/scene.json', { headers: { authorization: 'Bearer ' + token } });
  }
  const scene = await r.json();
  for (const e of scene.envmaps) $('envmap').add(new Option(e, e));
  for (const p of Object.keys(scene.presets.right)) $('preset').add(new Option(p, p));
  $('preset').value = 'fist';
  for (const k of scene.knob_presets) $('knobs').add(new Option(k, k));
  $('knobs').value = 'fast';
  if (params.get('mode')) $('mode').value = params.get('mode');
  if (params.get('hands')) $('hands').value = params.get('hands');

  const canvas = $('view');
  const gl = canvas.getContext('webgl2', { antialias: true, xrCompatible: true });
  if (!gl) throw new Error('WebGL2 is not available');
  const prog = program(gl, VS, FS), sprite = program(gl, SPRITE_VS, SPRITE_FS);
  const quad = gl.createVertexArray();
  gl.bindVertexArray(quad);
  const qb = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, qb);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(gl.getAttribLocation(sprite, 'p'));
  gl.vertexAttribPointer(gl.getAttribLocation(sprite, 'p'), 2, gl.FLOAT, false, 0, 0);
  gl.bindVertexArray(null);

  // The subject's hands, as the textures map onto them.
  const req = new Writer();
  req.str(1, scene.subject);
  const asset = await unary('relit.v1.Relit', 'GetSubject', req.finish());
  const hands = {};
  readFields(asset, (f, _, r) => {
    if (f !== 3) return;
    const h = {};
    readFields(r.bytes(), (g, __, s) => { if (g === 1) h.side = s.varint(); else if (g === 2) h.glb = s.bytes(); });
    const name = h.side === SIDE.right ? 'right' : 'left';
    const m = readGlb(h.glb);
    hands[name] = { mesh: m, gpu: meshBuffers(gl, prog, m), tex: texture(gl), pose: null, lit: false };
  });
  const frameTex = texture(gl);
  let haveFrame = false;

  let session = null; // { id, abort, seq, inflight, layout, env }
  // The light the user chose (a preset or an upload's sha256), kept when a session reopens
  // for other hands, knobs or mode; null: the envmap selector's preset.
  let light = null;
  function setLight(env) {
    light = env;
    if (session) { session.env = env; session.envChanged = true; }
  }
  const latencies = [];
  let seq = 0;
  let xr = null; // { session, refSpace, viewPose }

  async function open() {
    if (session) session.abort.abort();
    const layout = scene.layouts[$('hands').value] || scene.layouts.right;
    const mode = $('mode').value;
    stats.mode = mode;
    haveFrame = false;
    for (const h of Object.values(hands)) h.lit = false;
    const env = light || { preset: $('envmap').value };
    const o = {
      hands: layout.hands.map((h) => h.side), knobs: $('knobs').value, view: layout.view, envmap: env, fps: PUSH_HZ,
      delivery: mode === 'texture' ? DELIVERY_TEXTURE : DELIVERY_FRAMES, model: params.get('model') || '',
    };
    const abort = new AbortController();
    const s = { id: '', abort, inflight: false, layout, env, pending: null };
    session = s;
    try {
      const resp = await fetch('/relit.v1.Relit/Subscribe', { method: 'POST', headers: headers(), body: grpcFrame(openMsg(o).finish()), signal: abort.signal });
      s.id = resp.headers.get('relit-session') || '';
      stats.sessionId = s.id;
      for await (const m of grpcMessages(resp)) onReply(decodeReply(m));
      if (session === s) throw new GrpcError('the session ended');
    } catch (e) {
      if (e.name !== 'AbortError') { fail(e); if (session === s) setTimeout(open, 1000); }
    }
  }

  async function onReply(r) {
    if (r.error) { fail(r.error.code + ' ' + r.error.field + ': ' + r.error.message); return; }
    stats.model = r.model;
    if (r.clientTimeUs) {
      latencies.push((performance.timeOrigin + performance.now()) - r.clientTimeUs / 1000);
      if (latencies.length > 120) latencies.shift();
      const s = [...latencies].sort((a, b) => a - b);
      stats.latencyMs = { p50: s[Math.floor(s.length * 0.5)], p99: s[Math.min(s.length - 1, Math.floor(s.length * 0.99))] };
    }
    // Off-surface texels have alpha 0 but carry the colour bilinear lookups at chart borders
    // blend in: decoded premultiplied, they would turn black (dark rims and stars at poles).
    const upload = async (tex, bytes) => {
      const bmp = await createImageBitmap(new Blob([bytes], { type: 'image/png' }), { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, bmp);
    };
    try {
      for (const t of r.textures) {
        const h = hands[t.side === SIDE.right ? 'right' : 'left'];
        if (h) { await upload(h.tex, t.image); h.lit = true; }
      }
      if (r.views.length) { await upload(frameTex, r.views[0].image); haveFrame = true; }
      if (r.textures.length || r.views.length) stats.received++;
    } catch (e) { fail(e); }
  }

  // The hands' poses now: XR hand tracking when it is live, else the scripted motion.
  function currentHands(t) {
    const layout = session ? session.layout : scene.layouts.right;
    const target = $('preset').value;
    const k = 0.5 - 0.5 * Math.cos(t / 2000 * Math.PI);
    return layout.hands.map((h) => {
      const rel = scene.presets[h.side].relaxed, to = scene.presets[h.side][target];
      return { side: h.side, root: { position: h.position, orientation: h.orientation }, local: rel.map((q, j) => slerp(q, to[j], k)) };
    });
  }

  let lastPush = 0;
  async function push(handsNow, viewPose) {
    const s = session;
    const now = performance.now();
    if (!s || !s.id || s.inflight || now - lastPush < 1000 / PUSH_HZ - 1) return;
    lastPush = now;
    s.inflight = true;
    const body = new Writer();
    body.str(1, s.id);
    const env = s.envChanged ? s.env : null;
    s.envChanged = false;
    body.msg(2, frameMsg(++seq, handsNow, viewPose, env));
    try { await unary('relit.v1.Relit', 'Push', body.finish()); } catch (e) { fail(e); }
    s.inflight = false;
  }

  function draw(handsNow, viewProj, viewport) {
    gl.viewport(...viewport);
    if ($('mode').value === 'frames') {
      if (!haveFrame) return;
      gl.useProgram(sprite);
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.bindVertexArray(quad);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, frameTex);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      gl.disable(gl.BLEND);
      return;
    }
    gl.useProgram(prog);
    gl.enable(gl.DEPTH_TEST);
    gl.uniformMatrix4fv(gl.getUniformLocation(prog, 'viewProj'), false, viewProj);
    for (const p of handsNow) {
      const h = hands[p.side];
      if (!h || !h.lit) continue;
      const g = p.world || jointWorld(h.mesh, p.root, p.local);
      const J = new Float32Array(16 * g.length);
      g.forEach((m, j) => J.set(mmul(m, h.mesh.ibm.subarray(16 * j, 16 * j + 16)), 16 * j));
      gl.uniformMatrix4fv(gl.getUniformLocation(prog, 'J'), false, J);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, h.tex);
      gl.bindVertexArray(h.gpu.vao);
      gl.drawElements(gl.TRIANGLES, h.gpu.count, gl.UNSIGNED_INT, 0);
    }
    gl.disable(gl.DEPTH_TEST);
  }

  // Per-second rates for the overlay.
  let last = { t: performance.now(), received: 0, displayed: 0 };
  setInterval(() => {
    const now = performance.now(), dt = (now - last.t) / 1000;
    stats.ups = (stats.received - last.received) / dt;
    stats.fps = (stats.displayed - last.displayed) / dt;
    last = { t: now, received: stats.received, displayed: stats.displayed };
    $('stats').textContent =
      `${stats.mode} · ${stats.model || '…'}\nupdates ${stats.ups.toFixed(1)}/s · drawn ${stats.fps.toFixed(0)}/s\n` +
      `pose→${stats.mode === 'texture' ? 'texture' : 'frame'} p50 ${stats.latencyMs.p50.toFixed(0)} ms · p99 ${stats.latencyMs.p99.toFixed(0)} ms\n` +
      `received ${(stats.bytes / 1024).toFixed(0)} KiB · errors ${stats.errors}` + (stats.lastError ? `\n${stats.lastError}` : '');
  }, 1000);

  function tick(t) {
    requestAnimationFrame(tick);
    if (xr) return;
    const handsNow = currentHands(t);
    push(handsNow, null);
    const layout = session ? session.layout : scene.layouts.right;
    const v = layout.view;
    const viewProj = mmul(projection(v.fov, 0.01, 10), rigidInverse(mat(v.orientation, v.position)));
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.clearColor(0.08, 0.08, 0.1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    draw(handsNow, viewProj, [0, 0, canvas.width, canvas.height]);
    stats.displayed++;
  }

  // WebXR: an immersive session with hand tracking, where the browser has it.
  async function enterXR() {
    const s = await navigator.xr.requestSession('immersive-vr', { requiredFeatures: ['hand-tracking'] });
    await gl.makeXRCompatible();
    s.updateRenderState({ baseLayer: new XRWebGLLayer(s, gl) });
    const refSpace = await s.requestReferenceSpace('local');
    xr = { session: s, refSpace };
    stats.xr = true;
    s.addEventListener('end', () => { xr = null; stats.xr = false; });
    const onXRFrame = (t, frame) => {
      s.requestAnimationFrame(onXRFrame);
      const viewer = frame.getViewerPose(refSpace);
      if (!viewer) return;
      const tracked = [];
      for (const src of s.inputSources) {
        if (!src.hand || !hands[src.handedness]) continue;
        const joints = openxrFromXRHand(frame, src.hand, refSpace);
        if (!joints) continue;
        const p = poseFromOpenxr(hands[src.handedness].mesh, joints);
        tracked.push({ side: src.handedness, openxr: joints, root: p.root, local: p.local });
      }
      const vt = viewer.transform;
      const viewPose = { position: [vt.position.x, vt.position.y, vt.position.z], orientation: [vt.orientation.x, vt.orientation.y, vt.orientation.z, vt.orientation.w] };
      if (tracked.length) push(tracked.map((h) => ({ side: h.side, openxr: h.openxr })), viewPose);
      const layer = s.renderState.baseLayer;
      gl.bindFramebuffer(gl.FRAMEBUFFER, layer.framebuffer);
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      for (const view of viewer.views) {
        const vp = layer.getViewport(view);
        draw(tracked, mmul(new Float32Array(view.projectionMatrix), new Float32Array(view.transform.inverse.matrix)), [vp.x, vp.y, vp.width, vp.height]);
      }
      stats.displayed++;
    };
    s.requestAnimationFrame(onXRFrame);
  }
  if (navigator.xr && (await navigator.xr.isSessionSupported('immersive-vr').catch(() => false))) {
    $('xr').disabled = false;
    $('xr').onclick = () => enterXR().catch(fail);
  }

  for (const id of ['mode', 'hands', 'knobs']) $(id).onchange = open;
  // The motion's target pose ('preset') is read every animation frame (currentHands).
  $('envmap').onchange = () => setLight({ preset: $('envmap').value });
  $('file').onchange = async () => {
    const f = $('file').files[0];
    if (!f) return;
    const ext = f.name.split('.').pop().toLowerCase();
    try {
      // x-relit-upload: a header no cross-site form can send (the server refuses the upload
      // without it).
      const h = { 'x-relit-upload': '1' };
      if (token) h.authorization = 'Bearer ' + token;
      const r = await fetch('/envmap/' + ext, { method: 'POST', body: await f.arrayBuffer(), headers: h });
      const j = await r.json();
      if (!r.ok) throw new Error(j.error);
      setLight({ uploaded: j.sha256 });
    } catch (e) { fail(e); }
  };
  open();
  requestAnimationFrame(tick);
}

main().catch(fail);
