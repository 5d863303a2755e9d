// Validates batches of rendered Kubernetes objects strictly (k8s-schema.mjs) and judges them
// against expectations. Used by test/system/helm/api_schemas.py, which renders the chart.
//   node k8s-validate.mjs BATCH.json
// BATCH.json: [{"name": "...", "objects": [...], "expect": null | [{"object": "Kind/name glob",
//   "path": "path glob", "kind": "unknown-field|schema|api-rule|model"}, ...]}]
// expect null: every object must be valid. A list: the case is a deliberate defect, and the errors
// must be exactly what it lists - each expectation met by at least one error, no other error -
// so the same run shows the validator accepting the good objects around the defect.
// Prints one line per case (and per error); exits 1 if any case was not as expected.
import { readFileSync } from "node:fs";
import { validateObject, describe, KUBERNETES_VERSION } from "./k8s-schema.mjs";

function glob(pattern, s) {
  const re = new RegExp("^" + pattern.replace(/[.+^${}()|[\]\\]/g, "\\$&").replace(/\*/g, ".*").replace(/\?/g, ".") + "$");
  return re.test(s);
}

const batch = JSON.parse(readFileSync(process.argv[2], "utf8"));
let wrong = 0, objects = 0, positives = 0;
const unchecked = new Set();
console.log(`strict validation against the OpenAPI schemas of Kubernetes ${KUBERNETES_VERSION} (kubernetes-models) and prometheus-operator (@kubernetes-models/prometheus-operator)`);
for (const c of batch) {
  const errors = [];
  const kinds = {};
  for (const o of c.objects) {
    const r = await validateObject(o);
    const who = describe(o);
    kinds[o.kind] = (kinds[o.kind] || 0) + 1;
    for (const e of r.errors) errors.push({ object: who, ...e });
    for (const u of r.unchecked) unchecked.add(`${o.kind} ${u.path}`);
  }
  const summary = Object.entries(kinds).sort().map(([k, n]) => `${k} ${n}`).join(", ");
  if (!c.expect) {
    positives++;
    objects += c.objects.length;
    const ok = errors.length === 0 && c.objects.length > 0;
    if (!ok) wrong++;
    console.log(`${ok ? "ok  " : "FAIL"} ${c.name}: ${c.objects.length} objects ${ok ? "valid" : `, ${errors.length} error(s)`} (${summary})`);
    for (const e of errors) console.log(`       ${e.object} ${e.path}: ${e.message} [${e.kind}]`);
    continue;
  }
  const unmet = c.expect.filter((x) => !errors.some((e) => glob(x.object, e.object) && glob(x.path, e.path) && e.kind === x.kind));
  const extra = errors.filter((e) => !c.expect.some((x) => glob(x.object, e.object) && glob(x.path, e.path) && e.kind === x.kind));
  const ok = unmet.length === 0 && extra.length === 0;
  if (!ok) wrong++;
  const first = errors[0];
  console.log(`${ok ? "ok  " : "FAIL"} negative ${c.name}: ${ok ? `rejected, ${errors.length} error(s), e.g. ${first.object} ${first.path}: ${first.message}` : "not as expected"}`);
  for (const x of unmet) console.log(`       missing: ${x.kind} at ${x.object} ${x.path}`);
  for (const e of extra) console.log(`       unexpected: ${e.object} ${e.path}: ${e.message} [${e.kind}]`);
}
if (unchecked.size) console.log(`free-form (no schema below them, not checked): ${[...unchecked].sort().join("; ")}`);
console.log(`k8s-validate: ${positives} rendered variants, ${objects} objects; ${batch.length - positives} negative cases; ${wrong ? `${wrong} case(s) NOT as expected` : "all as expected"}`);
process.exit(wrong ? 1 : 0);
