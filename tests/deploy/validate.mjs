// Offline validation of the Kubernetes manifests (deploy/) and the Dockerfile (docker/).
//
//   node validate.mjs --repo ROOT --work DIR            validate ROOT/deploy and ROOT/docker
//   node validate.mjs --repo ROOT --work DIR --self-test also check that broken copies fail
//
// Needs (in node_modules beside this script or under NODE_PATH-like --modules DIR):
// kubernetes-models@4, yaml, typescript, dockerfile-utils; and `kubectl` on PATH.
// Checks, for every manifest file and every `kubectl kustomize` rendering of a Kustomization:
//  1. kubernetes-models `new Model(obj).validate()` (types, required fields, enums);
//  2. `tsc --strict` on typed literals (`const m: IDeployment = {...}`) — catches misspelled
//     fields (excess property checks);
//  3. cross references: Service/PDB selectors match a pod template, HPA targets exist, $(VAR)
//     arguments are defined, the Indexed Job's --shards equals its completions, every
//     component is used by an overlay;
//  4. security and the drain: every pod template has automountServiceAccountToken: false; a
//     rendering with the server has a NetworkPolicy selecting it and mounts the Secret
//     shellsmooth-secrets, and its terminationGracePeriodSeconds, preStop sleep and
//     GRACE_PERIOD agree with the server's own drain budget (server/drain.h); a batch Job has
//     activeDeadlineSeconds and a podFailurePolicy that fails the Job on bad input (exit 2, 3);
// and lints docker/Dockerfile with dockerfile-utils (any error or warning fails).
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const repo = path.resolve(opt("--repo", "."));
const work = path.resolve(opt("--work", "."));
const modules = path.resolve(opt("--modules", path.join(work, "node_modules")));
const selfTest = args.includes("--self-test");
const require = createRequire(path.join(modules, "noop.js"));
const YAML = require("yaml");
const { validate: lintDockerfile } = require("dockerfile-utils");

// apiVersion "apps/v1" → "kubernetes-models/apps/v1"; core "v1" → "kubernetes-models/v1".
function modelModule(apiVersion) {
  return require(`kubernetes-models/${apiVersion}`);
}

function walk(dir, out = []) {
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
    const p = path.join(dir, e.name);
    if (e.isDirectory()) walk(p, out);
    else out.push(p);
  }
  return out.sort();
}

function parseDocs(text, where) {
  return YAML.parseAllDocuments(text).map((d, i) => {
    if (d.errors.length) throw new Error(`${where} document ${i}: ${d.errors[0].message}`);
    return d.toJS();
  }).filter((o) => o !== null && o !== undefined);
}

// Collects {where, obj} for manifest files and kustomize renderings of `deployDir`.
function collect(deployDir, errors) {
  const files = walk(deployDir).filter((f) => /\.ya?ml$/.test(f));
  const objects = [];
  const kustomizations = [];
  const components = [];
  const usedComponents = new Set();
  for (const f of files) {
    const rel = path.relative(deployDir, f);
    let docs;
    try {
      docs = parseDocs(fs.readFileSync(f, "utf8"), rel);
    } catch (e) {
      errors.push(e.message);
      continue;
    }
    if (path.basename(f).startsWith("kustomization.")) {
      const k = docs[0] ?? {};
      if (k.kind === "Component") components.push(path.dirname(f));
      else kustomizations.push(path.dirname(f));
      for (const c of k.components ?? []) usedComponents.add(path.resolve(path.dirname(f), c));
      continue;
    }
    docs.forEach((obj, i) => objects.push({ where: `${rel}#${i}`, obj, rendering: null }));
  }
  for (const c of components) {
    if (!usedComponents.has(c)) {
      errors.push(`${path.relative(deployDir, c)}: component not used by any overlay (not rendered)`);
    }
  }
  const renderings = [];
  for (const k of kustomizations) {
    const rel = path.relative(deployDir, k) || ".";
    let out;
    try {
      out = execFileSync("kubectl", ["kustomize", k], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
    } catch (e) {
      errors.push(`kubectl kustomize ${rel}: ${String(e.stderr || e.message).trim()}`);
      continue;
    }
    const docs = parseDocs(out, `kustomize ${rel}`);
    renderings.push({ name: rel, docs });
    docs.forEach((obj, i) => objects.push({
      where: `kustomize ${rel} → ${obj.kind}/${obj.metadata?.name} (#${i})`, obj, rendering: rel,
    }));
  }
  return { objects, renderings, kustomizations };
}

async function validateModels(objects, errors) {
  for (const { where, obj } of objects) {
    if (!obj.apiVersion || !obj.kind) {
      errors.push(`${where}: no apiVersion/kind`);
      continue;
    }
    let mod;
    try {
      mod = modelModule(obj.apiVersion);
    } catch {
      errors.push(`${where}: unknown apiVersion ${obj.apiVersion}`);
      continue;
    }
    const Model = mod[obj.kind];
    if (typeof Model !== "function") {
      errors.push(`${where}: unknown kind ${obj.kind} in ${obj.apiVersion}`);
      continue;
    }
    try {
      new Model(obj).validate();
    } catch (e) {
      errors.push(`${where}: ${e.message}`);
    }
  }
}

// Typed literals checked by tsc: excess property checks catch misspelled fields.
function typeCheck(objects, dir, errors) {
  fs.mkdirSync(dir, { recursive: true });
  const imports = new Map();  // module → set of type names
  const lines = [];
  objects.forEach(({ where, obj }, i) => {
    if (!obj.apiVersion || !obj.kind) return;
    const mod = `kubernetes-models/${obj.apiVersion}`;
    if (!imports.has(mod)) imports.set(mod, new Set());
    const alias = `I${obj.kind}_${obj.apiVersion.replace(/[^A-Za-z0-9]/g, "_")}`;
    imports.get(mod).add(`I${obj.kind} as ${alias}`);
    lines.push(`// ${where}`);
    lines.push(`export const m${i}: ${alias} = ${JSON.stringify(obj, null, 2)};`);
  });
  const head = [...imports].map(([m, names]) => `import type { ${[...names].join(", ")} } from "${m}";`);
  const file = path.join(dir, "manifests.ts");
  fs.writeFileSync(file, [...head, "", ...lines, ""].join("\n"));
  fs.writeFileSync(path.join(dir, "tsconfig.json"), JSON.stringify({
    compilerOptions: {
      strict: true, noEmit: true, target: "es2020", module: "nodenext",
      moduleResolution: "nodenext", skipLibCheck: true, typeRoots: [],
      baseUrl: ".", paths: { "kubernetes-models/*": [path.join(modules, "kubernetes-models/*")] },
    },
    files: ["manifests.ts"],
  }, null, 2));
  // Resolve kubernetes-models from `modules` via a symlinked node_modules.
  const link = path.join(dir, "node_modules");
  if (!fs.existsSync(link)) fs.symlinkSync(modules, link, "dir");
  const tsc = path.join(modules, "typescript", "bin", "tsc");
  try {
    execFileSync(process.execPath, [tsc, "-p", dir], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
  } catch (e) {
    const text = String(e.stdout || "") + String(e.stderr || "");
    // Map "manifests.ts(LINE,COL): error ..." back to the manifest named in the comment above.
    const src = fs.readFileSync(file, "utf8").split("\n");
    for (const line of text.split("\n").filter((l) => l.includes("error"))) {
      const m = /manifests\.ts\((\d+),\d+\)/.exec(line);
      let owner = "";
      if (m) {
        for (let l = Number(m[1]) - 1; l >= 0; --l) {
          if (src[l].startsWith("// ")) { owner = src[l].slice(3); break; }
        }
      }
      errors.push(`tsc: ${owner ? owner + ": " : ""}${line.trim()}`);
    }
    if (!text.includes("error")) errors.push(`tsc failed: ${text.trim() || e.message}`);
  }
}

function podTemplates(docs) {
  return docs.filter((o) => o.spec?.template?.metadata).map((o) => ({
    owner: `${o.kind}/${o.metadata?.name}`, labels: o.spec.template.metadata.labels ?? {}, obj: o,
  }));
}
const matches = (selector, labels) =>
  Object.entries(selector ?? {}).every(([k, v]) => labels[k] === v);

function crossCheck(renderings, errors) {
  for (const { name, docs } of renderings) {
    const templates = podTemplates(docs);
    const configMaps = docs.filter((o) => o.kind === "ConfigMap");
    for (const o of docs) {
      const where = `kustomize ${name} → ${o.kind}/${o.metadata?.name}`;
      if (o.kind === "Service") {
        if (!templates.some((t) => matches(o.spec?.selector, t.labels))) {
          errors.push(`${where}: selector matches no pod template`);
        }
        for (const p of o.spec?.ports ?? []) {
          const target = p.targetPort;
          const named = templates.some((t) => (t.obj.spec.template.spec.containers ?? []).some(
            (c) => (c.ports ?? []).some((cp) => cp.name === target || cp.containerPort === target)));
          if (!named) errors.push(`${where}: targetPort ${target} is no container port`);
        }
      }
      if (o.kind === "PodDisruptionBudget" &&
          !templates.some((t) => matches(o.spec?.selector?.matchLabels, t.labels))) {
        errors.push(`${where}: selector matches no pod template`);
      }
      if (o.kind === "HorizontalPodAutoscaler") {
        const ref = o.spec?.scaleTargetRef ?? {};
        if (!docs.some((d) => d.kind === ref.kind && d.metadata?.name === ref.name)) {
          errors.push(`${where}: scaleTargetRef ${ref.kind}/${ref.name} not in the rendering`);
        }
      }
      if ((o.kind === "Deployment" || o.kind === "StatefulSet") && !matches(o.spec?.selector?.matchLabels,
                                              o.spec?.template?.metadata?.labels ?? {})) {
        errors.push(`${where}: selector does not match its pod template labels`);
      }
      if (o.kind === "Job" && o.spec?.completionMode === "Indexed") {
        const a = o.spec.template.spec.containers?.[0]?.args ?? [];
        const shards = Number(a[a.indexOf("--shards") + 1]);
        if (a.indexOf("--shards") < 0 || shards !== o.spec.completions) {
          errors.push(`${where}: --shards ${a[a.indexOf("--shards") + 1]} != completions ${o.spec.completions}`);
        }
        if (!a.includes("$(JOB_COMPLETION_INDEX)")) errors.push(`${where}: --shard is not $(JOB_COMPLETION_INDEX)`);
      }
    }
    for (const t of templates) {
      for (const c of t.obj.spec.template.spec.containers ?? []) {
        const defined = new Set((c.env ?? []).map((e) => e.name));
        for (const ef of c.envFrom ?? []) {
          const cm = configMaps.find((m) => m.metadata?.name === ef.configMapRef?.name);
          if (!cm) errors.push(`kustomize ${name} → ${t.owner}: envFrom ConfigMap ${ef.configMapRef?.name} missing`);
          else Object.keys(cm.data ?? {}).forEach((k) => defined.add(k));
        }
        if (t.obj.spec.completionMode === "Indexed") defined.add("JOB_COMPLETION_INDEX");
        for (const a of [...(c.command ?? []), ...(c.args ?? [])]) {
          for (const m of String(a).matchAll(/\$\(([A-Za-z_][A-Za-z0-9_]*)\)/g)) {
            if (!defined.has(m[1])) errors.push(`kustomize ${name} → ${t.owner}: $(${m[1]}) is not defined`);
          }
        }
      }
    }
  }
}

// The drain budget the server is built with (server/drain.h): name -> seconds.
function drainBudget() {
  const text = fs.readFileSync(path.join(repo, "server", "drain.h"), "utf8");
  const out = {};
  for (const m of text.matchAll(/constexpr double (k\w+Seconds) = (\d+(?:\.\d+)?);/g)) out[m[1]] = Number(m[2]);
  return out;
}

function securityCheck(renderings, errors) {
  const budget = drainBudget();
  for (const { name, docs } of renderings) {
    const configMaps = docs.filter((o) => o.kind === "ConfigMap");
    for (const t of podTemplates(docs)) {
      const where = `kustomize ${name} → ${t.owner}`;
      const spec = t.obj.spec.template.spec;
      if (spec.automountServiceAccountToken !== false) {
        errors.push(`${where}: automountServiceAccountToken is not false`);
      }
      if (t.obj.kind === "Job") {
        if (!(t.obj.spec.activeDeadlineSeconds > 0)) errors.push(`${where}: no activeDeadlineSeconds`);
        const failJob = (t.obj.spec.podFailurePolicy?.rules ?? []).find((r) => r.action === "FailJob");
        const codes = failJob?.onExitCodes?.values ?? [];
        if (!codes.includes(2) || !codes.includes(3)) {
          errors.push(`${where}: podFailurePolicy does not fail the Job on bad input (exit 2, 3)`);
        }
      }
      if (t.labels["app.kubernetes.io/component"] !== "server") continue;
      if (!docs.some((o) => o.kind === "NetworkPolicy" && matches(o.spec?.podSelector?.matchLabels, t.labels))) {
        errors.push(`${where}: no NetworkPolicy selects the server pods`);
      }
      if (!(spec.volumes ?? []).some((v) => v.secret?.secretName === "shellsmooth-secrets")) {
        errors.push(`${where}: does not mount the Secret shellsmooth-secrets`);
      }
      const c = (spec.containers ?? []).find((x) => x.name === "server");
      const vars = {};
      for (const ef of c?.envFrom ?? []) {
        Object.assign(vars, configMaps.find((m) => m.metadata?.name === ef.configMapRef?.name)?.data ?? {});
      }
      const arg = (c?.args ?? []).find((a) => a.startsWith("--grace-period="));
      const grace = arg === undefined ? NaN
        : Number(arg.slice("--grace-period=".length).replace(/\$\((\w+)\)/g, (_, v) => vars[v]));
      const stop = c?.lifecycle?.preStop?.exec?.command ?? [];
      const preStop = stop[0] === "sleep" ? Number(stop[1]) : NaN;
      const total = spec.terminationGracePeriodSeconds;
      if (total !== budget.kTerminationGracePeriodSeconds || preStop !== budget.kPreStopSeconds ||
          preStop + grace + budget.kDrainMarginSeconds !== total) {
        errors.push(`${where}: drain budget disagrees: terminationGracePeriodSeconds ${total}, preStop ` +
                    `sleep ${preStop}, --grace-period ${grace}, margin ${budget.kDrainMarginSeconds} ` +
                    `(server/drain.h: ${JSON.stringify(budget)})`);
      }
    }
  }
}

function lintDocker(file, errors) {
  const text = fs.readFileSync(file, "utf8");
  for (const d of lintDockerfile(text)) {
    // severity 1 = error, 2 = warning (LSP DiagnosticSeverity).
    if (d.severity <= 2) {
      errors.push(`${path.basename(file)}:${d.range.start.line + 1}: ${d.message}`);
    }
  }
  for (const needed of ["HEALTHCHECK", "EXPOSE", "USER", "ENTRYPOINT"]) {
    if (!new RegExp(`^${needed}\\b`, "m").test(text)) errors.push(`${path.basename(file)}: no ${needed}`);
  }
  if ((text.match(/^FROM\b/gm) ?? []).length < 2) errors.push(`${path.basename(file)}: not multi-stage`);
}

async function validateTree(deployDir, dockerfile, tsDir) {
  const errors = [];
  const { objects, renderings, kustomizations } = collect(deployDir, errors);
  await validateModels(objects, errors);
  typeCheck(objects, tsDir, errors);
  crossCheck(renderings, errors);
  securityCheck(renderings, errors);
  if (dockerfile) lintDocker(dockerfile, errors);
  return { errors, objects: objects.length, renderings: kustomizations.length };
}

function copyTree(from, to) {
  fs.rmSync(to, { recursive: true, force: true });
  fs.cpSync(from, to, { recursive: true });
}

// Breaks a copy of the tree in one way and expects `expect` in the errors.
async function expectFailure(label, mutate, expect) {
  const dir = path.join(work, "broken", label);
  copyTree(path.join(repo, "deploy"), path.join(dir, "deploy"));
  fs.mkdirSync(path.join(dir, "docker"), { recursive: true });
  fs.copyFileSync(path.join(repo, "docker", "Dockerfile"), path.join(dir, "docker", "Dockerfile"));
  mutate(dir);
  const { errors } = await validateTree(path.join(dir, "deploy"), path.join(dir, "docker", "Dockerfile"),
                                        path.join(dir, "ts"));
  const hit = errors.some((e) => expect.test(e));
  console.log(`self-test ${label}: ${hit ? "caught" : "NOT CAUGHT"}${errors.length ? " — " + errors[0] : ""}`);
  return hit;
}

function edit(file, from, to) {
  const text = fs.readFileSync(file, "utf8");
  if (!text.includes(from)) throw new Error(`self-test: '${from}' not in ${file}`);
  fs.writeFileSync(file, text.replace(from, to));
}

const result = await validateTree(path.join(repo, "deploy"), path.join(repo, "docker", "Dockerfile"),
                                  path.join(work, "ts"));
for (const e of result.errors) console.error(`FAIL ${e}`);
console.log(`${result.objects} objects (files + ${result.renderings} kustomize renderings): ` +
            `${result.errors.length} problems`);
let failed = result.errors.length > 0;

if (selfTest) {
  const dep = (d) => path.join(d, "deploy", "base", "server-statefulset.yaml");
  const job = (d) => path.join(d, "deploy", "components", "batch-farm", "batch-job.yaml");
  const checks = [
    // A misspelled field: only the TypeScript check sees it.
    ["misspelled-field", (d) => edit(dep(d), "imagePullPolicy:", "imagePullPolicyy:"),
     /tsc: .*imagePullPolicyy/],
    ["misspelled-nested-field", (d) => edit(dep(d), "readOnlyRootFilesystem:", "readOnlyRootFileSystem:"),
     /tsc: .*readOnlyRootFileSystem/],
    // A wrong type: the model validation sees it.
    ["wrong-type", (d) => edit(dep(d), "containerPort: 50051", "containerPort: fifty"),
     /server-statefulset\.yaml#0: .*containerPort/],
    ["bad-enum", (d) => edit(job(d), "completionMode: Indexed", "completionMode: Indexd"),
     /batch-job\.yaml#0: .*completionMode/],
    ["shards-mismatch", (d) => edit(job(d), "completions: 4", "completions: 5"),
     /--shards 4 != completions 5/],
    ["undefined-variable", (d) => edit(dep(d), "--threads=$(THREADS)", "--threads=$(THREAD)"),
     /\$\(THREAD\) is not defined/],
    ["service-account-token", (d) => edit(dep(d), "automountServiceAccountToken: false", "automountServiceAccountToken: true"),
     /automountServiceAccountToken is not false/],
    ["grace-mismatch", (d) => edit(path.join(d, "deploy", "base", "server-configmap.yaml"), 'GRACE_PERIOD: "570"', 'GRACE_PERIOD: "590"'),
     /drain budget disagrees/],
    ["no-network-policy", (d) => edit(path.join(d, "deploy", "base", "kustomization.yaml"), "  - server-networkpolicy.yaml\n", ""),
     /no NetworkPolicy selects the server pods/],
    ["batch-no-fail-fast", (d) => edit(job(d), "values: [2, 3]", "values: [2]"),
     /fails the Job on bad input|does not fail the Job on bad input/],
    ["dockerfile-typo", (d) => edit(path.join(d, "docker", "Dockerfile"), "EXPOSE 50051", "EXPOSE fifty"),
     /Dockerfile:\d+: /],
  ];
  for (const [label, mutate, expect] of checks) {
    if (!(await expectFailure(label, mutate, expect))) failed = true;
  }
}
process.exit(failed ? 1 : 0);
