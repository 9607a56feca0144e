// Renders shellsmooth's HTML pages in headless Chromium and checks what a person would see.
//
//   node html_report_browser.mjs --cli BUILD/bin/shellsmooth --data tests/data/smoke_bent_strip
//        --work DIR [--modules NODE_MODULES] [--chromium PATH]
//
// Writes, with the real CLI, `smooth --stage both --report r.json --report-html r.html` and a
// `batch` of three cases (one with a hostile name, one broken) into DIR, then with
// playwright-core (from --modules) driving the system Chromium:
//  - the report page loads nothing from elsewhere and logs no error;
//  - a laid-out <svg> histogram per metric with elements, each with its threshold inside the
//    plot (or the off-scale label), bar heights ordered as their counts, the bars painted
//    (pixels of the bars' colour in a screenshot of the plot);
//  - the convergence plot: two points per iteration row, higher for more failing elements;
//  - every data-key number equals report.json (exactly; the shown text to display precision),
//    and the summary shows the target's failing counts and t_total, visibly;
//  - the batch summary: one row per case with the CSV's status and counts, the hostile name
//    shown as text (no element made of it), each link opening that case's page.
// Without playwright-core (npm install failed) the same pages are checked through
// `chromium --dump-dom` and `--screenshot` (fewer checks; says so).
// Exit 0 pass, 1 fail, 77 skipped (no Chromium that starts: install the Debian package
// `chromium`).
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath, pathToFileURL } from "node:url";
import zlib from "node:zlib";

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length && args[i + 1] !== "" ? args[i + 1] : fallback;
};
const cli = path.resolve(opt("--cli", "build/bin/shellsmooth"));
const data = path.resolve(opt("--data", "tests/data/smoke_bent_strip"));
const work = path.resolve(opt("--work", fs.mkdtempSync(path.join(os.tmpdir(), "ss-html-"))));
const modules = opt("--modules", null);

let failures = 0,
  passes = 0;
function check(ok, what) {
  if (ok) {
    passes++;
  } else {
    failures++;
    console.log(`FAIL: ${what}`);
  }
  return ok;
}

// --- Chromium ---------------------------------------------------------------------------
function findChromium() {
  const candidates = [opt("--chromium", null), "/usr/bin/chromium", "/usr/bin/chromium-browser"];
  for (const c of candidates) {
    if (!c || !fs.existsSync(c)) continue;
    const r = spawnSync(c, ["--headless", "--no-sandbox", "--version"], {
      encoding: "utf8",
      timeout: 30000,
    });
    if (r.status === 0) return { path: c, version: r.stdout.trim() };
    console.log(`${c} does not start: ${(r.stderr || r.error || "").toString().slice(0, 300)}`);
  }
  return null;
}
const chromium = findChromium();
if (!chromium) {
  console.log("SKIPPED: no Chromium that starts (install the Debian package 'chromium')");
  process.exit(77);
}
console.log(`browser: ${chromium.path} (${chromium.version})`);

// --- the pages, written by the real CLI ---------------------------------------------------
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const geometry = path.join(data, "geometry.msh.gz"),
  mesh = path.join(data, "mesh.msh.gz");
execFileSync(
  cli,
  [
    "smooth",
    "-q",
    "--stage",
    "both",
    "--geometry",
    geometry,
    "--mesh",
    mesh,
    "-o",
    path.join(work, "out.msh"),
    "--report",
    path.join(work, "r.json"),
    "--report-html",
    path.join(work, "r.html"),
  ],
  { stdio: "inherit" },
);
const report = JSON.parse(fs.readFileSync(path.join(work, "r.json"), "utf8"));
const evil = `<b>x&amp;"q'%?`;
fs.writeFileSync(
  path.join(work, "cases.txt"),
  [
    `${evil} ${geometry} ${mesh}`,
    `plain ${geometry} ${mesh}`,
    `broken ${geometry} ${path.join(work, "missing.msh")}`,
  ].join("\n") + "\n",
);
const batch = spawnSync(
  cli,
  ["batch", "--list", path.join(work, "cases.txt"), "--output-dir", path.join(work, "batch")],
  { encoding: "utf8" },
);
check(
  batch.status === 11,
  `batch exits 11 (one failed case), got ${batch.status}: ${batch.stderr}`,
);
const csvRows = fs
  .readFileSync(path.join(work, "batch", "summary.csv"), "utf8")
  .trim()
  .split("\n")
  .slice(1);

// --- the JSON side ------------------------------------------------------------------------
function valueAt(root, key) {
  let v = root;
  for (const part of key.split(".")) {
    if (v === null || typeof v !== "object" || !(part in v)) return undefined;
    v = v[part];
  }
  return v;
}
const num = (s) =>
  s === "NaN" ? NaN : s === "Infinity" ? Infinity : s === "-Infinity" ? -Infinity : Number(s);
function sameValue(jsonValue, text) {
  if (typeof jsonValue === "number") return num(text) === jsonValue;
  // Strings, enums, int64 and the non-finite doubles ("NaN") are strings in protobuf JSON.
  if (typeof jsonValue === "string") return jsonValue === text;
  if (typeof jsonValue === "boolean") return String(jsonValue) === text;
  return false;
}
// Every keyed element: its value is the JSON's; a shown number agrees to display precision.
function checkKeyed(keyed) {
  let bad = 0;
  for (const e of keyed) {
    const v = valueAt(report, e.key);
    const claimed = e.value !== null ? e.value : e.text;
    if (v === undefined || !sameValue(v, claimed)) {
      if (bad++ < 10) check(false, `${e.key}: page ${claimed}, JSON ${JSON.stringify(v)}`);
      continue;
    }
    if (
      e.value !== null &&
      e.shown !== null &&
      e.shown !== "" &&
      Number.isFinite(Number(e.shown))
    ) {
      const exact = num(e.value),
        shown = Number(e.shown);
      if (Math.abs(shown - exact) > 1e-3 * Math.abs(exact)) {
        if (bad++ < 10) check(false, `${e.key}: shows ${e.shown} for ${e.value}`);
      }
    }
  }
  check(bad === 0, `${bad} keyed numbers disagree with report.json`);
  check(keyed.length > 300, `more than 300 keyed numbers (got ${keyed.length})`);
}

const metricsWithElements = Object.entries(report.after.metrics)
  .filter(([, m]) => m.count > 0)
  .map(([n]) => n);
const target = report.options.target.metric;
const mustShow = [
  `before.metrics.${target}.failing`,
  `after.metrics.${target}.failing`,
  "timings.t_total",
  "before.inverted",
  "after.inverted",
  ...metricsWithElements.flatMap((n) => [
    `before.metrics.${n}.failing`,
    `after.metrics.${n}.failing`,
  ]),
];

// --- PNG pixels (to see that plots are painted) -------------------------------------------
// Decodes an 8-bit RGB/RGBA non-interlaced PNG (what Chromium writes) into {width, height, rgba}.
function decodePng(buf) {
  let pos = 8,
    width = 0,
    height = 0,
    colorType = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos),
      type = buf.toString("ascii", pos + 4, pos + 8);
    const body = buf.subarray(pos + 8, pos + 8 + len);
    if (type === "IHDR") {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      if (body[8] !== 8 || body[12] !== 0) throw new Error("unsupported PNG");
      colorType = body[9];
    } else if (type === "IDAT") {
      idat.push(body);
    }
    pos += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : colorType === 2 ? 3 : 0;
  if (!bpp) throw new Error(`unsupported PNG colour type ${colorType}`);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * bpp,
    out = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)],
      line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? line[i - bpp] : 0,
        b = prev[i],
        c = i >= bpp ? prev[i - bpp] : 0;
      let p = 0;
      if (f === 1) p = a;
      else if (f === 2) p = b;
      else if (f === 3) p = (a + b) >> 1;
      else if (f === 4) {
        const pa = Math.abs(b - c),
          pb = Math.abs(a - c),
          pc = Math.abs(a + b - 2 * c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      line[i] = (line[i] + p) & 255;
    }
    for (let x = 0; x < width; x++) {
      out[(y * width + x) * 4] = line[x * bpp];
      out[(y * width + x) * 4 + 1] = line[x * bpp + 1];
      out[(y * width + x) * 4 + 2] = line[x * bpp + 2];
      out[(y * width + x) * 4 + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    prev = line;
  }
  return { width, height, rgba: out };
}
// Pixels of the "after" bars' blue (#2563c9 at 0.75 over white or the light fill-zone red).
function barPixels(png, box = null) {
  const x0 = box ? Math.max(0, Math.floor(box.x)) : 0,
    y0 = box ? Math.max(0, Math.floor(box.y)) : 0;
  const x1 = box ? Math.min(png.width, Math.ceil(box.x + box.width)) : png.width;
  const y1 = box ? Math.min(png.height, Math.ceil(box.y + box.height)) : png.height;
  let n = 0;
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * png.width + x) * 4,
        r = png.rgba[i],
        g = png.rgba[i + 1],
        b = png.rgba[i + 2];
      if (b > 170 && b - r > 70 && b - g > 40) n++;
    }
  }
  return n;
}

// --- with playwright-core -----------------------------------------------------------------
function loadPlaywright() {
  const places = [
    modules,
    path.join(path.dirname(fileURLToPath(import.meta.url)), "node_modules"),
  ].filter(Boolean);
  for (const dir of places) {
    try {
      return createRequire(path.join(dir, "noop.js"))("playwright-core");
    } catch {
      // try the next place
    }
  }
  return null;
}

async function withPlaywright(pw) {
  const browser = await pw.chromium.launch({
    executablePath: chromium.path,
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--no-first-run",
    ],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const elsewhere = [],
      errors = [];
    await page.route("**/*", (route) => {
      const url = route.request().url();
      if (url.startsWith("file:")) return route.continue();
      elsewhere.push(url);
      return route.abort();
    });
    page.on("pageerror", (e) => errors.push(String(e)));
    page.on("console", (m) => {
      if (m.type() === "error") errors.push(m.text());
    });

    // The report page.
    await page.goto(pathToFileURL(path.join(work, "r.html")).href);
    const seen = await page.evaluate(() => {
      const box = (el) => {
        const r = el.getBoundingClientRect();
        return {
          x: r.x + window.scrollX,
          y: r.y + window.scrollY,
          width: r.width,
          height: r.height,
        };
      };
      const visible = (el) => {
        const r = el.getBoundingClientRect();
        const s = getComputedStyle(el);
        return r.width > 0 && r.height > 0 && s.visibility !== "hidden" && s.display !== "none";
      };
      const figures = [...document.querySelectorAll("figure.hist")].map((f) => {
        const svg = f.querySelector("svg");
        const frame = svg && svg.querySelector("rect.frame");
        const bars = (cls) =>
          [...f.querySelectorAll(`rect.${cls}`)].map((r) => ({
            count: Number(r.dataset.value),
            height: r.getBBox().height,
          }));
        const threshold = svg && svg.querySelector("line.threshold");
        const tallest =
          svg &&
          [...svg.querySelectorAll("rect.bar-after")].sort(
            (a, b) => b.getBBox().height - a.getBBox().height,
          )[0];
        let hit = null;
        if (tallest) {
          tallest.scrollIntoView({ block: "center" });
          const r = tallest.getBoundingClientRect();
          const el = document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2);
          hit = el === tallest;
        }
        return {
          id: f.id,
          hasSvg: !!svg,
          svgBox: svg ? box(svg) : null,
          after: svg ? bars("bar-after") : [],
          before: svg ? bars("bar-before") : [],
          thresholdInside:
            threshold && frame
              ? (() => {
                  const t = threshold.getBBox(),
                    fr = frame.getBBox();
                  return t.x >= fr.x - 0.5 && t.x <= fr.x + fr.width + 0.5;
                })()
              : null,
          thresholdLabel: svg
            ? [...svg.querySelectorAll("text.threshold-label")].map((t) => t.textContent)
            : [],
          hit,
        };
      });
      const plot = document.querySelector("#convergence-plot");
      const points = plot
        ? [...plot.querySelectorAll("circle")].map((c) => ({
            key: c.dataset.key,
            value: c.dataset.value,
            cy: Number(c.getAttribute("cy")),
          }))
        : [];
      const keyed = [...document.querySelectorAll("[data-key]")].map((e) => ({
        key: e.dataset.key,
        value: e.hasAttribute("data-value") ? e.dataset.value : null,
        text: e.textContent,
        shown:
          e.tagName.toLowerCase() === "span" || e.tagName.toLowerCase() === "li"
            ? e.textContent
            : null,
        visible: visible(e) || e.closest("details:not([open])") !== null || e instanceof SVGElement,
      }));
      window.scrollTo(0, 0);
      return {
        figures,
        plotBox: plot ? box(plot) : null,
        points,
        keyed,
        title: document.title,
        svgCount: document.querySelectorAll("svg").length,
      };
    });
    check(
      elsewhere.length === 0,
      `the report page fetched nothing from elsewhere (${elsewhere.join(", ")})`,
    );
    check(errors.length === 0, `no page errors (${errors.join("; ")})`);
    check(
      seen.svgCount === metricsWithElements.length + 1,
      `${metricsWithElements.length} histograms + 1 convergence plot, got ${seen.svgCount} <svg>`,
    );
    const shot = await page.screenshot({ fullPage: true });
    fs.writeFileSync(path.join(work, "r.png"), shot);
    const png = decodePng(shot);
    for (const name of metricsWithElements) {
      const f = seen.figures.find((x) => x.id === `hist-${name}`);
      if (!check(f && f.hasSvg, `histogram of ${name}`)) continue;
      check(
        f.svgBox.width > 250 && f.svgBox.height > 120,
        `${name}: plot laid out (${f.svgBox.width}x${f.svgBox.height})`,
      );
      const m = report.after.metrics[name],
        b = report.before.metrics[name];
      check(
        f.after.length === m.histogram.counts.length &&
          f.before.length === b.histogram.counts.length,
        `${name}: one bar per bin`,
      );
      check(
        f.after.every((x, i) => x.count === m.histogram.counts[i]),
        `${name}: after bars carry the JSON counts`,
      );
      for (const side of [f.after, f.before]) {
        const ordered = side.every((x) =>
          side.every((y) => !(x.count > y.count) || x.height >= y.height - 0.01),
        );
        check(
          ordered && side.every((x) => x.count > 0 === x.height > 0.01),
          `${name}: bar heights follow the counts`,
        );
      }
      check(
        f.thresholdInside === true || f.thresholdLabel.some((t) => t.includes("threshold")),
        `${name}: threshold marked`,
      );
      check(f.hit === true, `${name}: the tallest bar is what is painted at its centre`);
      check(
        barPixels(png, f.svgBox) > 200,
        `${name}: bars painted (${barPixels(png, f.svgBox)} bar-coloured pixels)`,
      );
    }
    // Convergence: two points per row, and more failing is higher up (smaller cy).
    check(
      seen.points.length === 2 * report.iterations.length,
      `convergence: ${seen.points.length} points for ${report.iterations.length} rows`,
    );
    const failing = seen.points.filter((p) => p.key.endsWith(".failing"));
    check(
      failing.every((p, i) => Number(p.value) === report.iterations[i].failing),
      "convergence: failing points carry the JSON values",
    );
    check(
      failing.every((p) =>
        failing.every((q) => !(Number(p.value) > Number(q.value)) || p.cy < q.cy),
      ),
      "convergence: more failing is drawn higher",
    );
    check(seen.plotBox && seen.plotBox.width > 600, "convergence plot laid out");
    checkKeyed(seen.keyed);
    for (const key of mustShow) {
      const e = seen.keyed.find((k) => k.key === key && k.shown !== null);
      check(e && e.visible, `${key} is shown (${e ? e.text : "missing"})`);
    }

    // The batch summary and its links.
    await page.goto(pathToFileURL(path.join(work, "batch", "summary.html")).href);
    const summary = await page.evaluate(() => ({
      rows: [...document.querySelectorAll("#summary-table tbody tr")].map((tr) => ({
        cells: Object.fromEntries(
          [...tr.querySelectorAll("[data-col]")].map((td) => [td.dataset.col, td.textContent]),
        ),
        href: tr.querySelector("a") ? tr.querySelector("a").href : null,
      })),
      injected: document.querySelectorAll(
        "#summary-table tbody b, #summary-table tbody img, script",
      ).length,
    }));
    check(summary.injected === 0, "the hostile case name made no element");
    check(
      summary.rows.length === csvRows.length,
      `${csvRows.length} summary rows, got ${summary.rows.length}`,
    );
    for (let i = 0; i < Math.min(summary.rows.length, csvRows.length); i++) {
      const csv = csvRows[i].match(/^("(?:[^"]|"")*"|[^,]*),([^,]*),([^,]*),([^,]*),([^,]*),/);
      const name = csv[1].startsWith('"') ? csv[1].slice(1, -1).replaceAll('""', '"') : csv[1];
      const row = summary.rows[i];
      check(
        row.cells.case === name,
        `row ${i}: case ${JSON.stringify(row.cells.case)} is ${JSON.stringify(name)}`,
      );
      check(row.cells.status === csv[5], `row ${i}: status ${row.cells.status} is ${csv[5]}`);
      for (const [col, value] of [
        ["failing_before", csv[3]],
        ["failing_after", csv[4]],
      ]) {
        check(
          value === "-1" ? row.cells[col] === "–" : row.cells[col] === value,
          `row ${i}: ${col} ${row.cells[col]} is ${value}`,
        );
      }
      if (csv[5] === "ok") {
        if (!check(row.href !== null, `row ${i}: links its report`)) continue;
        check(fs.existsSync(fileURLToPath(row.href)), `row ${i}: link ${row.href} exists`);
        await page.goto(row.href);
        check(
          (await page.evaluate(() => document.querySelector("h1").textContent)) === name,
          `row ${i}: the link opens ${name}'s page`,
        );
        await page.goBack();
      } else {
        check(row.href === null, `row ${i}: a failed case links nothing`);
      }
    }
    check(
      elsewhere.length === 0,
      `the summary pages fetched nothing from elsewhere (${elsewhere.join(", ")})`,
    );
  } finally {
    await browser.close();
  }
}

// --- without playwright-core: the DOM Chromium builds and a screenshot --------------------
function withDumpDom() {
  console.log("playwright-core not found: checking with chromium --dump-dom and --screenshot only");
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "ss-chromium-"));
  const base = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    `--user-data-dir=${profile}`,
  ];
  const dom = (file) =>
    execFileSync(chromium.path, [...base, "--dump-dom", pathToFileURL(file).href], {
      encoding: "utf8",
      stdio: ["ignore", "pipe", "ignore"],
      maxBuffer: 64 << 20,
    });
  const html = dom(path.join(work, "r.html"));
  check(
    (html.match(/<svg/g) || []).length === metricsWithElements.length + 1,
    "histograms + convergence plot in the DOM",
  );
  const keyed = [
    ...html.matchAll(/<(\w+)[^>]*? data-key="([^"]*)"(?: data-value="([^"]*)")?[^>]*>([^<]*)/g),
  ].map((m) => {
    const unescape = (s) =>
      s
        .replaceAll("&lt;", "<")
        .replaceAll("&gt;", ">")
        .replaceAll("&quot;", '"')
        .replaceAll("&#39;", "'")
        .replaceAll("&amp;", "&");
    return {
      key: unescape(m[2]),
      value: m[3] === undefined ? null : unescape(m[3]),
      text: unescape(m[4]),
      shown: m[1] === "span" || m[1] === "li" ? unescape(m[4]) : null,
    };
  });
  checkKeyed(keyed);
  for (const key of mustShow)
    check(
      keyed.some((k) => k.key === key),
      `${key} is on the page`,
    );
  const shot = path.join(work, "r.png");
  execFileSync(
    chromium.path,
    [
      ...base,
      "--hide-scrollbars",
      "--window-size=1280,2400",
      `--screenshot=${shot}`,
      pathToFileURL(path.join(work, "r.html")).href,
    ],
    { stdio: "ignore" },
  );
  check(
    barPixels(decodePng(fs.readFileSync(shot))) > 200 * metricsWithElements.length,
    "histogram bars painted in the screenshot",
  );
  const summary = dom(path.join(work, "batch", "summary.html"));
  check(!/<tbody>[\s\S]*<b>/.test(summary), "the hostile case name made no element");
  check((summary.match(/<tr/g) || []).length === csvRows.length + 2, "one summary row per case");
  fs.rmSync(profile, { recursive: true, force: true });
}

const pw = loadPlaywright();
try {
  if (pw) await withPlaywright(pw);
  else withDumpDom();
} catch (e) {
  check(false, `exception: ${e.stack || e}`);
}
console.log(`html report browser test: ${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
