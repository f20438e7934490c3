#!/usr/bin/env node
// Decodes every EXT_meshopt_compression buffer view of a GLB with the reference decoder (npm
// package "meshoptimizer", MeshoptDecoder) and compares the bytes with the same view of an
// uncompressed GLB of the same mesh, which must match exactly.
//
// Usage: node check_meshopt.cjs COMPRESSED.glb UNCOMPRESSED.glb [COMPRESSED UNCOMPRESSED ...]
//
// The package is found in the folder named by MESHOPT_DECODER_DIR (a folder holding
// node_modules/meshoptimizer), else by Node's normal lookup.
// Output: one line per pair, "FILE: ok (V views, U -> C bytes)" or "FILE: PROBLEM".
// Exit status: 0 every pair matches, 1 a pair does not, 2 usage error, missing package or
// unreadable file.
"use strict";

const fs = require("fs");
const path = require("path");

function loadDecoder() {
  const candidates = [];
  if (process.env.MESHOPT_DECODER_DIR) {
    candidates.push(
      path.join(process.env.MESHOPT_DECODER_DIR, "node_modules", "meshoptimizer", "meshopt_decoder.cjs"));
  }
  candidates.push("meshoptimizer/meshopt_decoder.cjs");
  for (const candidate of candidates) {
    try {
      const loaded = require(candidate);
      return loaded.MeshoptDecoder || loaded;  // module.exports is the decoder itself
    } catch (e) {
      /* try the next */
    }
  }
  process.stderr.write("check_meshopt: the npm package meshoptimizer is missing " +
                       "(scripts/install-meshopt-decoder.sh)\n");
  process.exit(2);
}

function readGlb(file) {
  const bytes = fs.readFileSync(file);
  if (bytes.length < 28 || bytes.toString("latin1", 0, 4) !== "glTF" || bytes.readUInt32LE(4) !== 2 ||
      bytes.readUInt32LE(8) !== bytes.length) {
    throw new Error("bad GLB header");
  }
  const jsonLength = bytes.readUInt32LE(12);
  if (bytes.readUInt32LE(16) !== 0x4e4f534a) throw new Error("no JSON chunk");
  const json = JSON.parse(bytes.toString("utf8", 20, 20 + jsonLength));
  const binAt = 20 + jsonLength;
  if (bytes.readUInt32LE(binAt + 4) !== 0x004e4942) throw new Error("no BIN chunk");
  const bin = bytes.subarray(binAt + 8, binAt + 8 + bytes.readUInt32LE(binAt));
  return { json, bin, size: bytes.length };
}

// The parts of the document the compression must leave alone.
function unchanged(json) {
  const { accessors, meshes, nodes, materials, scenes } = json;
  return JSON.stringify({ accessors, meshes, nodes, materials, scenes });
}

function check(decoder, compressedFile, referenceFile) {
  const compressed = readGlb(compressedFile);
  const reference = readGlb(referenceFile);
  const problems = [];
  const json = compressed.json;
  for (const list of ["extensionsUsed", "extensionsRequired"]) {
    if (!(json[list] || []).includes("EXT_meshopt_compression")) {
      problems.push(list + " lacks EXT_meshopt_compression");
    }
  }
  if (unchanged(json) !== unchanged(reference.json)) {
    problems.push("accessors, meshes, nodes, materials or scenes differ from the uncompressed file");
  }
  const views = json.bufferViews || [];
  const referenceViews = reference.json.bufferViews || [];
  if (views.length === 0 || views.length !== referenceViews.length) {
    problems.push(views.length + " buffer views, the uncompressed file has " + referenceViews.length);
  }
  views.forEach((view, i) => {
    const ext = (view.extensions || {}).EXT_meshopt_compression;
    const expected = referenceViews[i] || {};
    if (!ext) {
      problems.push("bufferViews/" + i + ": not compressed");
      return;
    }
    const fallback = json.buffers[view.buffer];
    if (!fallback || fallback.uri !== undefined ||
        !((fallback.extensions || {}).EXT_meshopt_compression || {}).fallback) {
      problems.push("bufferViews/" + i + ": its buffer is not a fallback placeholder");
    }
    if (ext.byteStride * ext.count !== view.byteLength || view.byteLength !== expected.byteLength ||
        (view.byteOffset || 0) !== (expected.byteOffset || 0)) {
      problems.push("bufferViews/" + i + ": layout differs from the uncompressed view");
      return;
    }
    const source = compressed.bin.subarray(ext.byteOffset || 0, (ext.byteOffset || 0) + ext.byteLength);
    const target = new Uint8Array(ext.count * ext.byteStride);
    try {
      decoder.decodeGltfBuffer(target, ext.count, ext.byteStride, source, ext.mode, ext.filter);
    } catch (e) {
      problems.push("bufferViews/" + i + " (" + ext.mode + "): " + e.message);
      return;
    }
    const start = expected.byteOffset || 0;
    const want = reference.bin.subarray(start, start + expected.byteLength);
    const differ = want.findIndex((b, k) => b !== target[k]);
    if (differ >= 0) {
      problems.push("bufferViews/" + i + " (" + ext.mode + "): decoded byte " + differ + " differs");
    }
  });
  return { problems, views: views.length, from: reference.size, to: compressed.size };
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0 || files.length % 2 !== 0) {
    process.stderr.write("usage: node check_meshopt.cjs COMPRESSED.glb UNCOMPRESSED.glb [...]\n");
    process.exit(2);
  }
  const decoder = loadDecoder();
  await decoder.ready;
  let failed = 0;
  for (let i = 0; i < files.length; i += 2) {
    let result;
    try {
      result = check(decoder, files[i], files[i + 1]);
    } catch (e) {
      process.stdout.write(files[i] + ": " + e.message + "\n");
      process.exit(2);
    }
    if (result.problems.length === 0) {
      process.stdout.write(files[i] + ": ok (" + result.views + " views, " + result.from + " -> " +
                           result.to + " bytes)\n");
    } else {
      ++failed;
      for (const problem of result.problems) process.stdout.write(files[i] + ": " + problem + "\n");
    }
  }
  process.stdout.write("check_meshopt: " + (files.length / 2 - failed) + " of " + files.length / 2 +
                       " files decode to the uncompressed bytes\n");
  process.exit(failed === 0 ? 0 : 1);
}

main();
