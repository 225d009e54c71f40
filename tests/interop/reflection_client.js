#!/usr/bin/env node
// Interop check with a gRPC client nobody on this project wrote: Node.js
// @grpc/grpc-js, with the service discovered through server reflection
// alone (grpc-reflection-js), as grpcurl does: no .proto file is read.
//
//   node reflection_client.js --server 127.0.0.1:PORT --bvh FILE.bvh
//
// It lists the services, fetches the descriptor of circumplex.v1.StylizerService,
// builds a client from it (@grpc/proto-loader fromJSON), calls
// GetModelInfo, AnalyzeEmotion with the whole file in the header's
// bvh_text (no frame batches), and AnalyzeEmotion with a malformed file,
// whose google.rpc error details it decodes with the google.rpc types the
// server's reflection also serves. It
// checks what it can on its own, prints one JSON object with what it got
// (the C++ test compares that with the offline engine) and exits 0, or
// prints "interop: <reason>" and exits 1.
'use strict';

const fs = require('fs');
const path = require('path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');
const { Client: ReflectionClient } = require('grpc-reflection-js');

const SERVICE = 'circumplex.v1.StylizerService';
const DEADLINE_MS = 60000;

function fail(message) {
  process.stderr.write(`interop: ${message}\n`);
  process.exit(1);
}

function parseArgs(argv) {
  const args = {};
  for (let i = 2; i < argv.length; i += 2) {
    if (!argv[i].startsWith('--') || i + 1 >= argv.length) fail(`bad argument ${argv[i]}`);
    args[argv[i].slice(2)] = argv[i + 1];
  }
  if (!args.server || !args.bvh) fail('usage: reflection_client.js --server HOST:PORT --bvh FILE');
  return args;
}

function deadline() {
  return new Date(Date.now() + DEADLINE_MS);
}

// The google.rpc.Status in a failed call's grpc-status-details-bin trailer,
// with each detail unpacked: { code, message, details: [{ type, ... }] }.
async function decodeErrorDetails(reflection, err) {
  const raw = err.metadata ? err.metadata.get('grpc-status-details-bin') : [];
  if (raw.length !== 1) fail(`expected one grpc-status-details-bin trailer, got ${raw.length}`);
  const statusRoot = await reflection.fileContainingSymbol('google.rpc.Status');
  const detailsRoot = await reflection.fileContainingSymbol('google.rpc.ErrorInfo');
  const status = statusRoot.lookupType('google.rpc.Status').decode(raw[0]);
  const details = status.details.map((any) => {
    // protobufjs names fields as the descriptor does or in camelCase.
    const type = (any.type_url || any.typeUrl).replace(/^type.googleapis.com\//, '');
    return { type, ...detailsRoot.lookupType(type).toObject(
      detailsRoot.lookupType(type).decode(any.value)) };
  });
  return { code: status.code, message: status.message, details };
}

function unary(client, method, request) {
  return new Promise((resolve, reject) => {
    client[method](request, { deadline: deadline() }, (err, reply) =>
      err ? reject(err) : resolve(reply));
  });
}

// A client-streaming call with one message: the header carrying bvh_text.
function analyzeText(client, clipId, bvhText, windowStride = 1) {
  return new Promise((resolve, reject) => {
    const call = client.AnalyzeEmotion({ deadline: deadline() }, (err, reply) =>
      err ? reject(err) : resolve(reply));
    call.write({
      header: { clip: { clip_id: clipId, bvh_text: bvhText }, window_stride: windowStride },
    });
    call.end();
  });
}

async function main() {
  const args = parseArgs(process.argv);
  const credentials = grpc.credentials.createInsecure();

  // 1. Discovery, by reflection only.
  const reflection = new ReflectionClient(args.server, credentials);
  const services = await reflection.listServices();
  if (!services.includes(SERVICE)) fail(`reflection lists ${services.join(', ')}; no ${SERVICE}`);
  const root = await reflection.fileContainingSymbol(SERVICE);
  const definition = protoLoader.fromJSON(root.toJSON(), {
    keepCase: true, longs: String, enums: String, defaults: true, oneofs: true,
  });
  const Stylizer = grpc.loadPackageDefinition(definition).circumplex.v1.StylizerService;
  if (typeof Stylizer !== 'function') fail(`no client constructor for ${SERVICE}`);
  const methods = Object.keys(Stylizer.service);
  for (const m of ['AnalyzeEmotion', 'Stylize', 'GetModelInfo']) {
    if (!methods.includes(m)) fail(`reflected service has no ${m} (has ${methods.join(', ')})`);
  }
  const client = new Stylizer(args.server, credentials);

  // 2. GetModelInfo.
  const info = await unary(client, 'GetModelInfo', {});
  if (!/^fnv1a64:[0-9a-f]{16}$/.test(info.bundle_hash)) fail(`bundle_hash '${info.bundle_hash}'`);
  if (info.emotion_words.length < 1) fail('no emotion words');
  if (!(Number(info.limits.max_message_bytes) > 0)) fail('no max_message_bytes');

  // 3. AnalyzeEmotion with the whole BVH text in the header.
  const text = fs.readFileSync(args.bvh, 'utf8');
  const clipId = path.basename(args.bvh);
  const report = await analyzeText(client, clipId, text);
  const framesLine = /Frames:\s*(\d+)/.exec(text);
  if (report.clip_id !== clipId) fail(`clip_id '${report.clip_id}'`);
  if (framesLine && report.source_frames !== Number(framesLine[1])) {
    fail(`source_frames ${report.source_frames}, the file says ${framesLine[1]}`);
  }
  const { valence, arousal } = report.point;
  if (!(Math.hypot(valence, arousal) <= 1 + 1e-9)) fail(`point (${valence}, ${arousal}) off the disk`);
  if (report.timeline.length < 1) fail('empty timeline');

  // 4. A malformed file is refused with INVALID_ARGUMENT naming the line.
  let refusal = null;
  try {
    await analyzeText(client, 'bad.bvh', 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n');
  } catch (err) {
    refusal = err;
  }
  if (refusal === null) fail('a malformed BVH was accepted');
  if (refusal.code !== grpc.status.INVALID_ARGUMENT) {
    fail(`malformed BVH: code ${refusal.code} (${refusal.details}), expected INVALID_ARGUMENT`);
  }
  const errorDetails = await decodeErrorDetails(reflection, refusal);
  const errorInfo = errorDetails.details.find((d) => d.type === 'google.rpc.ErrorInfo');
  if (!errorInfo) fail(`no ErrorInfo in ${JSON.stringify(errorDetails)}`);
  const badRequest = errorDetails.details.find((d) => d.type === 'google.rpc.BadRequest');
  const fieldsOf = (bad) => (bad ? (bad.field_violations || bad.fieldViolations).map((v) => v.field)
    : []);

  // 5. A good file with an option out of range: INVALID_FIELD naming it.
  let badOption = null;
  try {
    await analyzeText(client, clipId, text, 5000);
  } catch (err) {
    badOption = err;
  }
  if (badOption === null) fail('window_stride 5000 was accepted');
  const optionDetails = await decodeErrorDetails(reflection, badOption);
  const optionInfo = optionDetails.details.find((d) => d.type === 'google.rpc.ErrorInfo');
  const optionBad = optionDetails.details.find((d) => d.type === 'google.rpc.BadRequest');

  client.close();
  process.stdout.write(JSON.stringify({
    services,
    methods,
    model_info: {
      bundle_hash: info.bundle_hash,
      emotion_words: info.emotion_words.length,
      max_message_bytes: Number(info.limits.max_message_bytes),
    },
    report: {
      clip_id: report.clip_id,
      valence,
      arousal,
      nearest_word: report.nearest_word,
      quadrant: report.quadrant,
      source_frames: report.source_frames,
      timeline_windows: report.timeline.length,
    },
    refusal: {
      code: refusal.code,
      details: refusal.details,
      status_code: errorDetails.code,
      reason: errorInfo.reason,
      domain: errorInfo.domain,
      fields: fieldsOf(badRequest),
    },
    bad_option: {
      code: badOption.code,
      reason: optionInfo ? optionInfo.reason : '',
      fields: fieldsOf(optionBad),
    },
  }) + '\n');
  process.exit(0);
}

main().catch((err) => fail(err && err.stack ? err.stack : String(err)));
