// Strict validation of Kubernetes objects against the OpenAPI schemas of npm kubernetes-models
// (Kubernetes v1.36.0) and @kubernetes-models/prometheus-operator, as the API server's strict
// field validation (`kubectl apply --validate=strict`) would judge them. Used by
// test/system/helm/api_schemas.sh (every rendered chart variant) and k8s-validate-selftest.mjs.
//
// The packages ship each schema compiled into an ajv validator (no JSON schema files), reached
// through the model class: `Model.prototype.validate` runs it. That validator checks types,
// required fields, enums and formats, but Kubernetes' OpenAPI has no additionalProperties:false,
// so a misspelled key (`replicaz`, `livenesProbe`) passes it silently. The unknown-field check
// here therefore runs the same validator once more on the object wrapped in recording Proxies and
// reads the schema off what the validator does:
//   - a struct's validator reads every property its schema defines (`data.minReadySeconds`,
//     present or not) and passes each nested value on to the validator of its $ref;
//   - a map's validator (additionalProperties: labels, nodeSelector, resources.limits)
//     enumerates the object's keys (for-in) and validates every value;
//   - a free-form object (type object without properties, e.g. runtime.RawExtension, or
//     x-kubernetes-preserve-unknown-fields) is neither read nor enumerated;
//   - int-or-string, Quantity and other scalars are not objects and hold no keys.
// An own key that was never read, on an object whose keys were not enumerated, is a field the
// schema does not define: an error, named by its path. One exception, found by comparing the
// packages' TypeScript declarations with their compiled validators: a property without any
// constraint compiles to no code at all, and the generator drops the constraints of properties
// named "description" (PriorityClass.description, CRD columns, JSONSchemaProps, two
// prometheus-operator receiver configs). Such a key is accepted where the declarations define it
// on a type whose properties cover everything the validator read on that object
// (invisibleProperties below); anywhere else it is still unknown. A free-form object's keys are reported as
// unchecked. The walk descends only into values the validator itself handed on, so every nested
// object is judged against the schema its parent's schema names.
//
// Beyond the OpenAPI schema the API server also validates names; the rules that a chart can break
// by rendering are checked too (see apiServerRules): object, container and port names, and label
// keys and values.
import * as coreV1 from "kubernetes-models/v1";
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { fileURLToPath } from "node:url";

export const KUBERNETES_VERSION = "1.36.0";  // kubernetes-models 5.x: "Update to Kubernetes v1.36.0"

const modelCache = new Map();

/** The model class of apiVersion/kind, or an error string. Only GA (vN) APIs are accepted. */
export async function modelFor(apiVersion, kind) {
  const key = `${apiVersion}/${kind}`;
  if (modelCache.has(key)) return modelCache.get(key);
  let result;
  const slash = typeof apiVersion === "string" ? apiVersion.lastIndexOf("/") : -2;
  const group = slash > 0 ? apiVersion.slice(0, slash) : "";
  const version = slash >= 0 ? apiVersion.slice(slash + 1) : apiVersion;
  if (typeof apiVersion !== "string" || typeof kind !== "string" || !apiVersion || !kind) {
    result = `apiVersion and kind must be strings (got ${JSON.stringify(apiVersion)}, ${JSON.stringify(kind)})`;
  } else if (!/^v[0-9]+$/.test(version)) {
    // The packages also carry removed beta APIs (extensions/v1beta1, policy/v1beta1, ...): a chart
    // for Kubernetes ${KUBERNETES_VERSION} uses the GA version of each kind.
    result = `apiVersion ${apiVersion} is not a GA API version; use the v1 (GA) API of ${kind}`;
  } else {
    let mod;
    try {
      if (group === "") mod = coreV1;
      else if (group === "monitoring.coreos.com")
        mod = await import(`@kubernetes-models/prometheus-operator/monitoring.coreos.com/${version}`);
      else mod = await import(`kubernetes-models/${group}/${version}`);
    } catch (e) {
      mod = null;
    }
    const cls = mod && mod[kind];
    if (cls && cls.apiVersion === apiVersion && cls.kind === kind && typeof cls.prototype.validate === "function")
      result = cls;
    else result = `no schema for apiVersion ${apiVersion} kind ${kind} in kubernetes-models (Kubernetes ${KUBERNETES_VERSION}) or @kubernetes-models/prometheus-operator`;
  }
  modelCache.set(key, result);
  return result;
}

let invisibleCache = null;

/**
 * [{declared: Set, invisible: Set}] for every model type whose TypeScript interface declares
 * properties that its compiled validator never mentions (so never reads).
 */
export function invisibleProperties() {
  if (invisibleCache) return invisibleCache;
  invisibleCache = [];
  const modules = fileURLToPath(new URL("./node_modules/", import.meta.url));
  const walk = (dir, pkg) => {
    for (const e of readdirSync(dir, { withFileTypes: true })) {
      const p = join(dir, e.name);
      if (e.isDirectory()) { if (e.name !== "_schemas" && e.name !== "node_modules") walk(p, pkg); continue; }
      if (!e.name.endsWith(".d.ts")) continue;
      let js, dts;
      try { js = readFileSync(p.slice(0, -5) + ".js", "utf8"); dts = readFileSync(p, "utf8"); } catch { continue; }
      const imp = /_schemas\/(\w+)\.js"/.exec(js);
      const body = /export interface I\w+(?: extends \w+)? \{([\s\S]*?)\n\}/.exec(dts);
      if (!imp || !body) continue;
      const declared = new Set([...body[1].matchAll(/^ {4}"([^"]+)"\??:/gm)].map((m) => m[1]));
      let schema;
      try { schema = readFileSync(join(pkg, "_schemas", imp[1] + ".js"), "utf8"); } catch { continue; }
      const invisible = [...declared].filter((k) => !schema.includes("." + k) && !schema.includes(`"${k}"`));
      if (invisible.length) invisibleCache.push({ type: imp[1], declared, invisible: new Set(invisible) });
    }
  };
  for (const pkg of ["kubernetes-models", "@kubernetes-models/prometheus-operator", "@kubernetes-models/apimachinery"]) {
    try { walk(join(modules, pkg), join(modules, pkg)); } catch { /* package absent: nothing invisible from it */ }
  }
  return invisibleCache;
}

function declaredInvisible(key, read) {
  return invisibleProperties().some((t) => t.invisible.has(key) && [...read].every((r) => t.declared.has(r)));
}

function isObject(v) {
  return v !== null && typeof v === "object" && !Array.isArray(v);
}

function pathOf(parts) {
  let s = "";
  for (const p of parts) s += typeof p === "number" ? `[${p}]` : (s ? "." : "") + p;
  return s || "(root)";
}

/** Wraps `root` so that every read and key enumeration of it and its nested values is recorded. */
function recorder(root) {
  const seen = new Map();  // target -> {read: Set, enumerated: bool, proxy}
  const wrap = (target) => {
    if (target === null || typeof target !== "object") return target;
    let rec = seen.get(target);
    if (rec) return rec.proxy;
    rec = { read: new Set(), enumerated: false, proxy: null };
    rec.proxy = new Proxy(target, {
      get(t, prop, receiver) {
        if (typeof prop === "string") rec.read.add(prop);
        const v = Reflect.get(t, prop, receiver);
        return typeof prop === "string" && Object.prototype.hasOwnProperty.call(t, prop) ? wrap(v) : v;
      },
      has(t, prop) {
        if (typeof prop === "string") rec.read.add(prop);
        return Reflect.has(t, prop);
      },
      ownKeys(t) {
        rec.enumerated = true;
        return Reflect.ownKeys(t);
      },
    });
    seen.set(target, rec);
    return rec.proxy;
  };
  return { proxy: wrap(root), seen };
}

function ajvErrors(cls, data) {
  try {
    cls.prototype.validate.call(data);
    return [];
  } catch (e) {
    if (Array.isArray(e.errors))
      return e.errors.map((x) => {
        const parts = x.instancePath.split("/").slice(1).map((p) => (/^[0-9]+$/.test(p) ? Number(p) : p.replace(/~1/g, "/").replace(/~0/g, "~")));
        let msg = x.message || x.keyword;
        if (x.params && x.params.allowedValues) msg += ` (${x.params.allowedValues.join(", ")})`;
        return { path: pathOf(parts), message: msg, kind: "schema" };
      });
    return [{ path: "(root)", message: String(e.message || e), kind: "schema" }];
  }
}

/** Keys the schema does not define, and free-form objects whose keys no schema checks. */
function unknownFields(cls, obj) {
  const { proxy, seen } = recorder(obj);
  try {
    cls.prototype.validate.call(proxy);
  } catch (e) {
    // type errors are reported by ajvErrors; the reads are what counts here
  }
  const errors = [], unchecked = [];
  const walk = (v, parts) => {
    if (v === null || typeof v !== "object") return;
    const rec = seen.get(v);
    if (Array.isArray(v)) {
      if (rec) v.forEach((x, i) => rec.read.has(String(i)) && walk(x, parts.concat(i)));
      return;
    }
    const keys = Object.keys(v);
    if (!rec || (!rec.enumerated && rec.read.size === 0)) {
      if (keys.length) unchecked.push({ path: pathOf(parts), keys });
      return;
    }
    for (const k of keys) {
      if (rec.enumerated || rec.read.has(k)) walk(v[k], parts.concat(k));
      else if (declaredInvisible(k, rec.read)) continue;
      else errors.push({ path: pathOf(parts.concat(k)), message: `unknown field "${k}"`, kind: "unknown-field" });
    }
  };
  walk(obj, []);
  return { errors, unchecked };
}

// --- What the API server validates beyond the OpenAPI schema, where a chart can get it wrong.
const DNS1123_LABEL = /^[a-z0-9]([-a-z0-9]*[a-z0-9])?$/;
const DNS1123_SUBDOMAIN = /^[a-z0-9]([-a-z0-9]*[a-z0-9])?(\.[a-z0-9]([-a-z0-9]*[a-z0-9])?)*$/;
const DNS1035_LABEL = /^[a-z]([-a-z0-9]*[a-z0-9])?$/;
const LABEL_NAME = /^([A-Za-z0-9][-A-Za-z0-9_.]*)?[A-Za-z0-9]$/;
const IANA_SVC_NAME = /^[a-z0-9]([-a-z0-9]*[a-z0-9])?$/;  // plus: <= 15 chars, a letter, no "--"

function apiServerRules(obj) {
  const errs = [];
  const bad = (path, message) => errs.push({ path, message, kind: "api-rule" });
  const md = isObject(obj.metadata) ? obj.metadata : {};
  const name = md.name;
  // Services and most named objects: DNS-1035 label for Services, DNS-1123 subdomain otherwise.
  if (typeof name !== "string" || !name) bad("metadata.name", "is required");
  else if (obj.kind === "Service" ? !(name.length <= 63 && DNS1035_LABEL.test(name)) : !(name.length <= 253 && DNS1123_SUBDOMAIN.test(name)))
    bad("metadata.name", `"${name}" is not a valid ${obj.kind === "Service" ? "DNS-1035 label (<= 63, a-z0-9-, starts with a letter)" : "DNS-1123 subdomain"}`);
  for (const where of ["labels"]) {
    const labels = md[where];
    if (!isObject(labels)) continue;
    for (const [k, v] of Object.entries(labels)) {
      const slash = k.lastIndexOf("/");
      const prefix = slash >= 0 ? k.slice(0, slash) : "", nm = slash >= 0 ? k.slice(slash + 1) : k;
      if ((prefix && !(prefix.length <= 253 && DNS1123_SUBDOMAIN.test(prefix))) || !(nm.length <= 63 && LABEL_NAME.test(nm)))
        bad(`metadata.${where}.${k}`, "label key is not a valid qualified name");
      if (typeof v !== "string" || !(v === "" || (v.length <= 63 && LABEL_NAME.test(v))))
        bad(`metadata.${where}.${k}`, `label value ${JSON.stringify(v)} is not valid (<= 63 chars, alphanumeric, -_. inside)`);
    }
  }
  const svcName = (n) => typeof n === "string" && n.length <= 15 && IANA_SVC_NAME.test(n) && /[a-z]/.test(n) && !n.includes("--");
  const podSpecs = [];
  if (obj.kind === "Pod" && isObject(obj.spec)) podSpecs.push(["spec", obj.spec]);
  if (isObject(obj.spec) && isObject(obj.spec.template) && isObject(obj.spec.template.spec)) podSpecs.push(["spec.template.spec", obj.spec.template.spec]);
  for (const [base, spec] of podSpecs) {
    for (const list of ["initContainers", "containers"]) {
      (Array.isArray(spec[list]) ? spec[list] : []).forEach((c, i) => {
        if (!isObject(c)) return;
        if (!(typeof c.name === "string" && c.name.length <= 63 && DNS1123_LABEL.test(c.name)))
          bad(`${base}.${list}[${i}].name`, `container name ${JSON.stringify(c.name)} is not a DNS-1123 label`);
        (Array.isArray(c.ports) ? c.ports : []).forEach((p, j) => {
          if (isObject(p) && p.name !== undefined && !svcName(p.name))
            bad(`${base}.${list}[${i}].ports[${j}].name`, `port name ${JSON.stringify(p.name)} is not an IANA service name (<= 15 chars, a-z0-9-, a letter)`);
        });
      });
    }
  }
  if (obj.kind === "Service" && isObject(obj.spec) && Array.isArray(obj.spec.ports)) {
    obj.spec.ports.forEach((p, j) => {
      if (isObject(p) && p.name !== undefined && !(typeof p.name === "string" && p.name.length <= 63 && DNS1123_LABEL.test(p.name)))
        bad(`spec.ports[${j}].name`, `port name ${JSON.stringify(p.name)} is not a DNS-1123 label`);
      if (isObject(p) && typeof p.targetPort === "string" && !svcName(p.targetPort))
        bad(`spec.ports[${j}].targetPort`, `named targetPort ${JSON.stringify(p.targetPort)} is not an IANA service name`);
    });
  }
  return errs;
}

/**
 * Validates one object. Returns {errors: [{path, message, kind}], unchecked: [{path, keys}]}:
 * kind "schema" (the package's validator), "unknown-field" (strict), "api-rule", "model".
 */
export async function validateObject(obj) {
  if (!isObject(obj)) return { errors: [{ path: "(root)", message: "not an object", kind: "model" }], unchecked: [] };
  const cls = await modelFor(obj.apiVersion, obj.kind);
  if (typeof cls === "string") return { errors: [{ path: "(root)", message: cls, kind: "model" }], unchecked: [] };
  const data = JSON.parse(JSON.stringify(obj));
  const strict = unknownFields(cls, data);
  return { errors: [...ajvErrors(cls, data), ...strict.errors, ...apiServerRules(data)], unchecked: strict.unchecked };
}

export function describe(obj) {
  const md = isObject(obj) && isObject(obj.metadata) ? obj.metadata : {};
  return `${isObject(obj) ? obj.kind : "?"}/${md.name || "?"}`;
}
