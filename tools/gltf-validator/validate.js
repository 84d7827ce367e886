// Validates glTF / GLB files with the Khronos glTF-Validator and prints one line per file.
// Usage: node validate.js [--expect-errors] FILE...
// Exit 1 when any file has an error (or, with --expect-errors, when any file has none),
// and when no file is given: a check that validates nothing must not pass.
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function main() {
  const args = process.argv.slice(2);
  const expectErrors = args[0] === '--expect-errors';
  const files = expectErrors ? args.slice(1) : args;
  if (files.length === 0) {
    console.error('validate.js: no files given');
    process.exit(1);
  }
  let failed = 0;
  for (const file of files) {
    const data = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(data, {
      uri: path.basename(file),
      maxIssues: 100,
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          const p = path.resolve(path.dirname(file), decodeURIComponent(uri));
          fs.readFile(p, (err, d) => (err ? reject(err.toString()) : resolve(new Uint8Array(d))));
        }),
    });
    const i = report.issues;
    console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    for (const m of i.messages) {
      if (m.severity <= 1) console.log(`  [${m.severity === 0 ? 'error' : 'warning'}] ${m.code} ${m.pointer || ''}: ${m.message}`);
    }
    if (expectErrors ? i.numErrors === 0 : i.numErrors > 0) failed++;
  }
  if (failed > 0) {
    console.error(`${failed} of ${files.length} file(s) ${expectErrors ? 'passed but should have failed' : 'have errors'}`);
    process.exit(1);
  }
}
main().catch((e) => { console.error(e); process.exit(1); });
