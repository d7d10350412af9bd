// Prints the Khronos glTF-Validator JSON report of .gltf/.glb files.
// Usage: node tests/validator/validate.mjs FILE...   One file: the report object; several: an
// array of reports in argument order. Exit 0 when every report was produced.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node validate.mjs FILE...');
  process.exit(2);
}

async function validate(file) {
  const dir = path.dirname(path.resolve(file));
  return validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 1000,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const target = path.resolve(dir, decodeURIComponent(uri));
        if (!target.startsWith(dir + path.sep)) return reject(new Error('outside asset folder'));
        fs.readFile(target, (err, data) => (err ? reject(err) : resolve(new Uint8Array(data))));
      }),
  });
}

try {
  const reports = [];
  for (const f of files) reports.push(await validate(f));
  console.log(JSON.stringify(files.length === 1 ? reports[0] : reports, null, 2));
} catch (e) {
  console.error(String(e));
  process.exit(1);
}
