# `npm run generate` (buf generate): the protobuf-es code for the repository's proto/, into
# gen/. tests/browser.rs fails when the descriptor embedded there differs from proto/.
version: v2
inputs:
  - directory: ../../../proto
plugins:
  - local: node_modules/.bin/protoc-gen-es
    out: gen
    opt: target=js
clean: true
