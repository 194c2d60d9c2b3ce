// Validates glTF files with the Khronos glTF validator; prints each file's issues and exits 1
// when any file has an error (or a warning, with --warnings-are-errors).
// Usage: node validate.js [--warnings-are-errors] FILE...
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: file,
    maxIssues: 50,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  return report;
}

(async () => {
  const args = process.argv.slice(2);
  const strict = args[0] === '--warnings-are-errors';
  const files = strict ? args.slice(1) : args;
  let failed = false;
  for (const file of files) {
    const r = await validate(file);
    const n = r.issues;
    console.log(`${file}: ${n.numErrors} errors, ${n.numWarnings} warnings, ${n.numInfos} infos, ${n.numHints} hints`);
    for (const m of n.messages) console.log(`  [${['error', 'warning', 'info', 'hint'][m.severity]}] ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (n.numErrors > 0 || (strict && n.numWarnings > 0)) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => {
  console.error(e);
  process.exit(2);
});
