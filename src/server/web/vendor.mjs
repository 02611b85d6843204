// Writes vendor/: the libraries the viewer imports, from the pinned devDependencies, so the
// binary serves them and nothing is fetched at run time. Run by `npm run generate`.
//
// - three/: three.js's module build and the addons the viewer uses, each minified in place
//   (same exports and relative imports as the package's files).
// - protobuf-es.js: @bufbuild/protobuf (runtime and codegenv2, which gen/ imports) with
//   Connect's gRPC-Web transport, one ES module so every import shares one copy.
// - iwer.js: Meta's WebXR emulation runtime (the page's `?xr=emulate`), as published.
import * as esbuild from 'esbuild';
import fs from 'node:fs';
import path from 'node:path';

const out = 'vendor';
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out);
const version = (pkg) => JSON.parse(fs.readFileSync(`node_modules/${pkg}/package.json`, 'utf8')).version;

const threeFiles = {
  'three.core.js': 'build/three.core.js',
  'three.module.js': 'build/three.module.js',
  'addons/loaders/GLTFLoader.js': 'examples/jsm/loaders/GLTFLoader.js',
  'addons/utils/BufferGeometryUtils.js': 'examples/jsm/utils/BufferGeometryUtils.js',
  'addons/utils/SkeletonUtils.js': 'examples/jsm/utils/SkeletonUtils.js',
};
for (const [to, from] of Object.entries(threeFiles)) {
  const src = fs.readFileSync(path.join('node_modules/three', from), 'utf8');
  const { code } = await esbuild.transform(src, { minify: true, format: 'esm', legalComments: 'inline' });
  fs.mkdirSync(path.dirname(path.join(out, 'three', to)), { recursive: true });
  fs.writeFileSync(path.join(out, 'three', to), code);
}
fs.copyFileSync('node_modules/three/LICENSE', path.join(out, 'three', 'LICENSE'));

await esbuild.build({
  stdin: {
    contents: [
      "export * from '@bufbuild/protobuf';",
      "export * from '@bufbuild/protobuf/codegenv2';",
      "export * from '@connectrpc/connect';",
      "export { createGrpcWebTransport } from '@connectrpc/connect-web';",
    ].join('\n'),
    resolveDir: '.',
  },
  bundle: true,
  minify: true,
  format: 'esm',
  legalComments: 'inline',
  outfile: path.join(out, 'protobuf-es.js'),
  logLevel: 'warning',
});

fs.copyFileSync('node_modules/iwer/build/iwer.module.min.js', path.join(out, 'iwer.js'));
fs.copyFileSync('node_modules/iwer/LICENSE', path.join(out, 'iwer.LICENSE'));

const versions = Object.fromEntries(
  ['three', '@bufbuild/protobuf', '@connectrpc/connect', '@connectrpc/connect-web', 'iwer'].map((p) => [p, version(p)]),
);
fs.writeFileSync(
  path.join(out, 'README.md'),
  [
    '# Vendored libraries (written by `npm run generate`; do not edit)',
    '',
    '| file | package | version | licence |',
    '|---|---|---|---|',
    `| three/ | three | ${versions.three} | MIT (three/LICENSE) |`,
    `| protobuf-es.js | @bufbuild/protobuf, @connectrpc/connect, @connectrpc/connect-web | ${versions['@bufbuild/protobuf']}, ${versions['@connectrpc/connect']}, ${versions['@connectrpc/connect-web']} | Apache-2.0 |`,
    `| iwer.js | iwer | ${versions.iwer} | MIT (iwer.LICENSE) |`,
    '',
  ].join('\n'),
);
