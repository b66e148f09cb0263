// Validates a glTF file with the Khronos glTF-Validator: prints the error count and the
// first errors as JSON; exits 0 only without errors.
import validator from 'gltf-validator';
import fs from 'fs';

const file = process.argv[2];
const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
const errors = report.issues.messages.filter((m) => m.severity === 0).slice(0, 5);
console.log(JSON.stringify({ errors: report.issues.numErrors, warnings: report.issues.numWarnings, first: errors }));
process.exit(report.issues.numErrors === 0 ? 0 : 1);
