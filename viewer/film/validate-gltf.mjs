// Validates a glTF binary with the Khronos glTF validator (npm `gltf-validator`) and prints
// its report's summary as JSON: {"errors", "warnings", "infos", "hints", "messages": [...]}.
// Usage: node viewer/film/validate-gltf.mjs FILE.glb  (exit 1 when the validator reports errors).
import { readFileSync } from "node:fs";
import { validateBytes } from "gltf-validator";

const file = process.argv[2];
if (!file) {
  console.error("usage: node validate-gltf.mjs FILE.glb");
  process.exit(2);
}
const report = await validateBytes(new Uint8Array(readFileSync(file)), { maxIssues: 200 });
const i = report.issues;
const out = {
  file,
  validator: report.validatorVersion,
  errors: i.numErrors,
  warnings: i.numWarnings,
  infos: i.numInfos,
  hints: i.numHints,
  messages: i.messages.map((m) => `${["error", "warning", "info", "hint"][m.severity]} ${m.code} ${m.pointer ?? ""}: ${m.message}`),
  info: report.info,
};
console.log(JSON.stringify(out, null, 2));
process.exit(i.numErrors > 0 ? 1 : 0);
