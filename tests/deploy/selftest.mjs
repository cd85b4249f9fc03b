// The validators must fail on broken files: the real deploy/ files pass, and each mutation below
// (a typo, a wrong type, a missing field, a broken project rule) must be reported with the
// expected message. Usage: node selftest.mjs SOURCE_DIR
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { createRequire } from "node:module";
import { validateK8sObject, k8sRules, validateComposeText } from "./validate.mjs";

const require = createRequire(
  process.env.ROTORDEM_DEPLOY_NODE_MODULES ? `${process.env.ROTORDEM_DEPLOY_NODE_MODULES}/package.json`
    : import.meta.url);
const { parseAllDocuments, stringify } = require("yaml");

const source = process.argv[2];
const k8sDir = join(source, "deploy", "k8s");
const files = [
  ...readdirSync(k8sDir).filter((f) => f.endsWith(".yaml")).map((f) => join(k8sDir, f)),
  ...readdirSync(join(k8sDir, "autoscaling")).map((f) => join(k8sDir, "autoscaling", f)),
];
const objects = files.flatMap((f) => parseAllDocuments(readFileSync(f, "utf8")).map((d) => d.toJS()))
  .filter((o) => o && o.kind !== "Kustomization");
const composeText = readFileSync(join(source, "deploy", "compose.yaml"), "utf8");

async function k8sProblems(objs) {
  const out = [];
  for (const o of objs) out.push(...(await validateK8sObject(o)));
  return out.concat(k8sRules(objs));
}

const find = (objs, kind, name) => objs.find((o) => o.kind === kind && o.metadata.name === name);
const k8sCases = [
  ["typo in a Deployment field", (o) => { find(o, "Deployment", "rotordem-api").spec.replica = 1; },
    '"/spec/replica" unknown field'],
  ["typo in a container field", (o) => { find(o, "Deployment", "rotordem-worker").spec.template.spec.containers[0].imag = "x"; },
    '"/spec/template/spec/containers/0/imag" unknown field'],
  ["replicas as a string", (o) => { find(o, "Deployment", "rotordem-worker").spec.replicas = "two"; },
    '"/spec/replicas" must be integer'],
  ["no containers", (o) => { delete find(o, "StatefulSet", "rotordem-redis").spec.template.spec.containers; },
    "must have required property containers"],
  ["a port as a name in containerPort", (o) => { find(o, "Deployment", "rotordem-api").spec.template.spec.containers[0].ports[0].containerPort = "http"; },
    "containerPort\" must be integer"],
  ["typo in a KEDA trigger", (o) => { find(o, "ScaledObject", "rotordem-worker").spec.triggers[0].metdata = {}; },
    '"/spec/triggers/0/metdata" unknown field'],
  ["two API replicas", (o) => { find(o, "Deployment", "rotordem-api").spec.replicas = 2; },
    '"/spec/replicas" must be 1'],
  ["rolling update of the API", (o) => { find(o, "Deployment", "rotordem-api").spec.strategy.type = "RollingUpdate"; },
    "must be Recreate"],
  ["writable root filesystem", (o) => { find(o, "Deployment", "rotordem-worker").spec.template.spec.containers[0].securityContext.readOnlyRootFilesystem = false; },
    "readOnlyRootFilesystem\" must be true"],
  ["root user", (o) => { find(o, "Deployment", "rotordem-api").spec.template.spec.securityContext.runAsUser = 0; },
    "runAsUser\" must be a non-root uid"],
  ["no memory limit", (o) => { delete find(o, "Deployment", "rotordem-worker").spec.template.spec.containers[0].resources.limits.memory; },
    "resources/limits/memory\" is missing"],
  ["no readiness probe", (o) => { delete find(o, "Deployment", "rotordem-api").spec.template.spec.containers[0].readinessProbe; },
    "readinessProbe\" is missing"],
  ["a probe on an undeclared port", (o) => { find(o, "Deployment", "rotordem-api").spec.template.spec.containers[0].livenessProbe.httpGet.port = "web"; },
    "names port web"],
  ["a Service selecting nothing", (o) => { find(o, "Service", "rotordem-api").spec.selector = { "app.kubernetes.io/name": "rotordem-ap" }; },
    "matches no workload's pods"],
  ["a ConfigMap that does not exist", (o) => { find(o, "Deployment", "rotordem-api").spec.template.spec.volumes.find((v) => v.configMap).configMap.name = "rotordem-conf"; },
    "rotordem-conf is not defined"],
];

function composeMutated(fn) {
  const doc = parseAllDocuments(composeText, { merge: true })[0].toJS();
  fn(doc);
  return stringify(doc);
}
const composeCases = [
  ["a fixed host port on the scaled worker", (d) => { d.services.worker.ports = ["127.0.0.1:9000:9000"]; },
    "a scaled service publishes no port"],
  ["the API on every interface", (d) => { d.services.api.ports = ["8080:8080"]; },
    "must be published on 127.0.0.1 only"],
  ["a misspelt service key", (d) => { d.services.api.healthchek = d.services.api.healthcheck; delete d.services.api.healthcheck; },
    "must NOT have additional properties (healthchek)"],
  ["no health check on redis", (d) => { delete d.services.redis.healthcheck; },
    "/services/redis/healthcheck/test\" is missing"],
  ["an undeclared secret", (d) => { d.services.worker.secrets = ["worker_tokn"]; },
    "worker_tokn is not declared under secrets"],
  ["ports not a list", (d) => { d.services.api.ports = 8080; },
    "/services/api/ports\" must be array"],
  ["no resource limits", (d) => { delete d.services.worker.deploy.resources; },
    "/services/worker/deploy/resources/limits/cpus\" is missing"],
  ["a container name on the scaled worker", (d) => { d.services.worker.container_name = "worker"; },
    "a scaled service has no fixed name"],
];

let failures = 0;
const base = await k8sProblems(objects);
if (base.length) { failures++; console.log("FAIL the real manifests do not pass:", base); }
const composeBase = validateComposeText(composeText);
if (composeBase.length) { failures++; console.log("FAIL the real compose file does not pass:", composeBase); }

for (const [label, mutate, expected] of k8sCases) {
  const objs = structuredClone(objects);
  mutate(objs);
  const problems = await k8sProblems(objs);
  const hit = problems.find((p) => p.includes(expected));
  if (hit) console.log(`ok   k8s: ${label}: ${hit}`);
  else { failures++; console.log(`FAIL k8s: ${label}: expected "${expected}", got ${JSON.stringify(problems)}`); }
}
for (const [label, mutate, expected] of composeCases) {
  const problems = validateComposeText(composeMutated(mutate));
  const hit = problems.find((p) => p.includes(expected));
  if (hit) console.log(`ok   compose: ${label}: ${hit}`);
  else { failures++; console.log(`FAIL compose: ${label}: expected "${expected}", got ${JSON.stringify(problems)}`); }
}
const total = k8sCases.length + composeCases.length;
console.log(`${total - failures} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
