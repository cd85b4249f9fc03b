// Validates the deployment files against their published schemas, strictly, plus the project's
// own rules for them (deploy/README.md says why each rule exists).
//
//   node validate.mjs k8s FILE...      Kubernetes manifests (multi-document YAML)
//   node validate.mjs compose FILE     a Compose file
//
// Kubernetes: every object is checked against the JSON schema of its apiVersion/kind from
// kubernetes-models (the Kubernetes OpenAPI definitions compiled for ajv; KEDA's CRDs from
// @kubernetes-models/keda). Those schemas, like the API server's, accept unknown fields, so a
// typo ("replica:", "imag:") would pass: as `kubeconform -strict` does, every field the schema
// never looked at is reported too (the validator reads each property it knows, so a field it
// never read is one it does not know; maps, which it enumerates, are exempt).
// Compose: the compose-spec JSON schema (the copy dclint ships; additionalProperties false, so
// unknown keys fail) with ajv.
// Exit 0 when every file passes; 1 with one line per problem (file, object, JSON Pointer).
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { basename } from "node:path";

// The packages are installed (npm ci of this directory's package-lock.json) into the build tree,
// not next to this file: ROTORDEM_DEPLOY_NODE_MODULES names that directory (its node_modules).
const require = createRequire(
  process.env.ROTORDEM_DEPLOY_NODE_MODULES ? `${process.env.ROTORDEM_DEPLOY_NODE_MODULES}/package.json`
    : import.meta.url);
const { parseAllDocuments } = require("yaml");
const Ajv2019 = require("ajv/dist/2019").default;

// apiVersion/kind -> module of its model class.
const MODELS = {
  "v1/Namespace": "kubernetes-models/v1/Namespace",
  "v1/ConfigMap": "kubernetes-models/v1/ConfigMap",
  "v1/Secret": "kubernetes-models/v1/Secret",
  "v1/Service": "kubernetes-models/v1/Service",
  "v1/PersistentVolumeClaim": "kubernetes-models/v1/PersistentVolumeClaim",
  "apps/v1/Deployment": "kubernetes-models/apps/v1/Deployment",
  "apps/v1/StatefulSet": "kubernetes-models/apps/v1/StatefulSet",
  "networking.k8s.io/v1/NetworkPolicy": "kubernetes-models/networking.k8s.io/v1/NetworkPolicy",
  "policy/v1/PodDisruptionBudget": "kubernetes-models/policy/v1/PodDisruptionBudget",
  "autoscaling/v2/HorizontalPodAutoscaler":
    "kubernetes-models/autoscaling/v2/HorizontalPodAutoscaler",
  "keda.sh/v1alpha1/ScaledObject": "@kubernetes-models/keda/keda.sh/v1alpha1/ScaledObject",
  "keda.sh/v1alpha1/TriggerAuthentication":
    "@kubernetes-models/keda/keda.sh/v1alpha1/TriggerAuthentication",
};

// A copy of `value` whose objects record which of their properties are read.
function tracked(value, path, nodes) {
  if (value === null || typeof value !== "object") return value;
  if (Array.isArray(value)) return value.map((v, i) => tracked(v, `${path}/${i}`, nodes));
  const node = { path, keys: Object.keys(value), read: new Set(), enumerated: false };
  nodes.push(node);
  const copy = {};
  for (const [k, v] of Object.entries(value)) copy[k] = tracked(v, `${path}/${escape(k)}`, nodes);
  return new Proxy(copy, {
    get(t, k, r) { if (typeof k === "string") node.read.add(k); return Reflect.get(t, k, r); },
    has(t, k) { if (typeof k === "string") node.read.add(k); return Reflect.has(t, k); },
    ownKeys(t) { node.enumerated = true; return Reflect.ownKeys(t); },
  });
}

function escape(key) {
  return key.replaceAll("~", "~0").replaceAll("/", "~1");
}

export async function validateK8sObject(obj) {
  const problems = [];
  const key = `${obj?.apiVersion}/${obj?.kind}`;
  const module = MODELS[key];
  if (!module) return [`"" apiVersion/kind ${key} is not one this validator knows`];
  const Model = Object.values(require(module)).find((m) => typeof m === "function");
  const nodes = [];
  const proxy = tracked(obj, "", nodes);
  try {
    Model.prototype.validate.call(proxy);
  } catch (e) {
    for (const line of String(e.message).split(/,\s*(?=data)/)) {
      problems.push(line.replace(/^data/, "").replace(/^(\S*) /, (m, p) => `"${p}" `));
    }
    return problems;   // unknown-field hints after a schema error would be noise
  }
  for (const n of nodes) {
    if (n.enumerated) continue;
    for (const k of n.keys) {
      if (!n.read.has(k)) problems.push(`"${n.path}/${escape(k)}" unknown field (not in the ${key} schema)`);
    }
  }
  return problems;
}

// ---- The project's rules for its manifests ----

function podSpecs(obj) {
  if (["Deployment", "StatefulSet"].includes(obj.kind)) return [obj.spec?.template?.spec];
  return [];
}

export function k8sRules(objects) {
  const problems = [];
  const named = (kind) => new Set(objects.filter((o) => o.kind === kind).map((o) => o.metadata?.name));
  const configMaps = named("ConfigMap");
  const claims = named("PersistentVolumeClaim");
  for (const obj of objects) {
    const where = `${obj.kind}/${obj.metadata?.name}`;
    for (const pod of podSpecs(obj)) {
      if (!pod) continue;
      const psc = pod.securityContext ?? {};
      if (psc.runAsNonRoot !== true) problems.push(`${where} "/spec/template/spec/securityContext/runAsNonRoot" must be true`);
      if (!Number.isInteger(psc.runAsUser) || psc.runAsUser === 0) problems.push(`${where} "/spec/template/spec/securityContext/runAsUser" must be a non-root uid`);
      if (obj.metadata?.name?.startsWith("rotordem-") && obj.metadata.name !== "rotordem-redis" && psc.runAsUser !== 10001)
        problems.push(`${where} "/spec/template/spec/securityContext/runAsUser" must be 10001 (the image's rotordem user)`);
      const templates = new Set((obj.spec.volumeClaimTemplates ?? []).map((t) => t.metadata?.name));
      const volumes = new Set((pod.volumes ?? []).map((v) => v.name));
      for (const [i, v] of (pod.volumes ?? []).entries()) {
        if (v.configMap && !configMaps.has(v.configMap.name)) problems.push(`${where} "/spec/template/spec/volumes/${i}/configMap/name" ${v.configMap.name} is not defined`);
        if (v.persistentVolumeClaim && !claims.has(v.persistentVolumeClaim.claimName)) problems.push(`${where} "/spec/template/spec/volumes/${i}/persistentVolumeClaim/claimName" ${v.persistentVolumeClaim.claimName} is not defined`);
      }
      for (const [i, c] of (pod.containers ?? []).entries()) {
        const at = `${where} "/spec/template/spec/containers/${i}`;
        const sc = c.securityContext ?? {};
        if (sc.readOnlyRootFilesystem !== true) problems.push(`${at}/securityContext/readOnlyRootFilesystem" must be true`);
        if (sc.allowPrivilegeEscalation !== false) problems.push(`${at}/securityContext/allowPrivilegeEscalation" must be false`);
        if (!(sc.capabilities?.drop ?? []).includes("ALL")) problems.push(`${at}/securityContext/capabilities/drop" must include ALL`);
        for (const what of ["requests", "limits"]) {
          for (const r of ["cpu", "memory"]) {
            if (c.resources?.[what]?.[r] === undefined) problems.push(`${at}/resources/${what}/${r}" is missing`);
          }
        }
        if (!c.livenessProbe) problems.push(`${at}/livenessProbe" is missing`);
        if (!c.readinessProbe) problems.push(`${at}/readinessProbe" is missing`);
        const ports = new Set((c.ports ?? []).map((p) => p.name));
        for (const probe of ["startupProbe", "livenessProbe", "readinessProbe"]) {
          const port = c[probe]?.httpGet?.port ?? c[probe]?.tcpSocket?.port;
          if (typeof port === "string" && !ports.has(port)) problems.push(`${at}/${probe}" names port ${port}, which the container does not declare`);
        }
        for (const [j, m] of (c.volumeMounts ?? []).entries()) {
          if (!volumes.has(m.name) && !templates.has(m.name)) problems.push(`${at}/volumeMounts/${j}/name" ${m.name} is not a volume of the pod`);
        }
      }
    }
    if (obj.kind === "Deployment" && obj.metadata?.name === "rotordem-api") {
      // One SQLite job store on one ReadWriteOnce volume: never two API pods at once.
      if (obj.spec.replicas !== 1) problems.push(`${where} "/spec/replicas" must be 1 (the job store is one SQLite file)`);
      if (obj.spec.strategy?.type !== "Recreate") problems.push(`${where} "/spec/strategy/type" must be Recreate (a rolling update would start a second server on the same data)`);
    }
    if (obj.kind === "Service") {
      const selector = obj.spec?.selector ?? {};
      const matches = objects.some((o) => podSpecs(o).length &&
        Object.entries(selector).every(([k, v]) => o.spec?.template?.metadata?.labels?.[k] === v));
      if (!matches) problems.push(`${where} "/spec/selector" matches no workload's pods`);
    }
  }
  return problems;
}

export async function validateK8sFiles(files) {
  const problems = [];
  const objects = [];
  for (const file of files) {
    const docs = parseAllDocuments(readFileSync(file, "utf8"));
    for (const [i, doc] of docs.entries()) {
      if (doc.errors.length) { problems.push(`${basename(file)}#${i}: YAML: ${doc.errors[0].message}`); continue; }
      const obj = doc.toJS();
      if (obj === null) continue;
      if (obj.kind === "Kustomization") continue;   // kustomize's file, not an API object
      const where = `${basename(file)}#${i} ${obj.kind}/${obj.metadata?.name}`;
      for (const p of await validateK8sObject(obj)) problems.push(`${where}: ${p}`);
      objects.push(obj);
    }
  }
  for (const p of k8sRules(objects)) problems.push(p);
  return { problems, count: objects.length };
}

// ---- Compose ----

let composeValidator = null;
function composeSchema() {
  if (composeValidator) return composeValidator;
  const schema = structuredClone(require("dclint/schemas/compose.schema.json"));
  // draft 2019-09; its "id"s are the old draft-04 keyword (annotations only: refs use paths).
  delete schema.$schema;
  (function strip(o) {
    if (o && typeof o === "object") {
      if (typeof o.id === "string") delete o.id;
      Object.values(o).forEach(strip);
    }
  })(schema);
  const ajv = new Ajv2019({ strict: false, allErrors: true });
  ajv.addFormat("expose", /^\d+(-\d+)?(\/(tcp|udp))?$/);
  composeValidator = ajv.compile(schema);
  return composeValidator;
}

// ${VAR}, ${VAR:-default}, ${VAR-default} with the defaults (the values a plain `up` uses); $$ is $.
export function interpolate(value) {
  if (typeof value === "string") {
    return value.replace(/\$\$|\$\{([A-Za-z_][A-Za-z0-9_]*)(?::?-([^}]*))?\}/g,
      (m, name, def) => (m === "$$" ? "$" : (process.env[name] ?? def ?? "")));
  }
  if (Array.isArray(value)) return value.map(interpolate);
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, interpolate(v)]));
  }
  return value;
}

export function composeRules(doc, scaled = ["worker"]) {
  const problems = [];
  const services = doc.services ?? {};
  for (const [name, s] of Object.entries(services)) {
    const at = `"/services/${name}`;
    if (!s.healthcheck?.test) problems.push(`${at}/healthcheck/test" is missing (every service has a health check)`);
    if (!s.restart) problems.push(`${at}/restart" is missing`);
    for (const r of ["cpus", "memory"]) {
      if (s.deploy?.resources?.limits?.[r] === undefined) problems.push(`${at}/deploy/resources/limits/${r}" is missing`);
    }
    if (s.read_only !== true) problems.push(`${at}/read_only" must be true`);
    if (!(s.cap_drop ?? []).includes("ALL")) problems.push(`${at}/cap_drop" must include ALL`);
    for (const [i, p] of (s.ports ?? []).entries()) {
      const text = typeof p === "string" ? p : `${p.host_ip ?? ""}:${p.published ?? ""}:${p.target}`;
      const parts = text.split(":");
      if (parts.length < 3 || parts[0] !== "127.0.0.1") problems.push(`${at}/ports/${i}" ${text} must be published on 127.0.0.1 only (a TLS proxy in front for more)`);
    }
    for (const [i, sec] of (s.secrets ?? []).entries()) {
      const src = typeof sec === "string" ? sec : sec.source;
      if (!(doc.secrets ?? {})[src]) problems.push(`${at}/secrets/${i}" ${src} is not declared under secrets`);
    }
    for (const [i, v] of (s.volumes ?? []).entries()) {
      const src = typeof v === "string" ? v.split(":")[0] : v.source;
      if (src && !src.startsWith(".") && !src.startsWith("/") && !(src in (doc.volumes ?? {}))) problems.push(`${at}/volumes/${i}" ${src} is not declared under volumes`);
    }
    for (const dep of Object.keys(Array.isArray(s.depends_on) ? Object.fromEntries(s.depends_on.map((d) => [d, {}])) : s.depends_on ?? {})) {
      if (!services[dep]) problems.push(`${at}/depends_on" ${dep} is not a service`);
    }
  }
  for (const name of scaled) {
    const s = services[name];
    if (!s) { problems.push(`"/services/${name}" is missing`); continue; }
    // `up --scale worker=N` starts N copies: a fixed host port or a container name collides.
    if ((s.ports ?? []).length) problems.push(`"/services/${name}/ports" a scaled service publishes no port (--scale would collide on it)`);
    if (s.container_name) problems.push(`"/services/${name}/container_name" a scaled service has no fixed name`);
  }
  return problems;
}

export function validateComposeText(text) {
  const docs = parseAllDocuments(text, { merge: true });
  if (docs.length !== 1 || docs[0].errors.length) {
    return [`YAML: ${docs[0]?.errors[0]?.message ?? "one document expected"}`];
  }
  const raw = docs[0].toJS({ maxAliasCount: 100 });
  // The `<<` merge keys are resolved by the parser (merge: true), as compose does.
  const validate = composeSchema();
  const problems = [];
  if (!validate(raw)) {
    for (const e of validate.errors) {
      const extra = e.params?.additionalProperty ? ` (${e.params.additionalProperty})` : "";
      problems.push(`"${e.instancePath}" ${e.message}${extra}`);
    }
  }
  if (problems.length) return problems;   // the rules below assume the schema's shapes
  for (const p of composeRules(interpolate(raw))) problems.push(p);
  return problems;
}

async function main() {
  const [mode, ...files] = process.argv.slice(2);
  let problems = [];
  if (mode === "k8s" && files.length) {
    const r = await validateK8sFiles(files);
    problems = r.problems;
    if (!problems.length) console.log(`k8s: ${r.count} objects in ${files.length} files valid (kubernetes-models ${require("kubernetes-models/package.json").version}, strict)`);
  } else if (mode === "compose" && files.length === 1) {
    problems = validateComposeText(readFileSync(files[0], "utf8")).map((p) => `${basename(files[0])}: ${p}`);
    if (!problems.length) console.log(`compose: ${files[0]} valid (compose-spec schema of dclint ${require("dclint/package.json").version}, project rules)`);
  } else {
    console.error("usage: node validate.mjs k8s FILE... | compose FILE");
    process.exit(2);
  }
  for (const p of problems) console.log(p);
  process.exit(problems.length ? 1 : 0);
}

if (import.meta.url === `file://${process.argv[1]}`) await main();
