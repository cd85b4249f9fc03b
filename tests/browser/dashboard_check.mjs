// The dashboard in headless Chromium (puppeteer-core), against a live server that
// tests/browser/dashboard_test.py started with a finished and a running job:
//   node dashboard_check.mjs CONFIG.json
// CONFIG: {url, chromium, finished: {id, points, speeds}, running: {id}, invalid: {document,
// pointers}, screenshot}. Prints one line per check; exits non-zero on the first failure.
import fs from "node:fs";
import puppeteer from "puppeteer-core";

const config = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const TIMEOUT_MS = 30000;

function check(ok, what, detail) {
  if (!ok) {
    console.error("FAIL: " + what + (detail ? ": " + detail : ""));
    throw new Error(what);
  }
  console.log("ok: " + what + (detail ? " (" + detail + ")" : ""));
}

const browser = await puppeteer.launch({
  executablePath: config.chromium,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
  defaultViewport: {width: 1500, height: 1250},
});
let failed = false;
try {
  const page = await browser.newPage();
  const errors = [];
  let phase = "load";
  page.on("console", (m) => { if (m.type() === "error") errors.push([phase, m.text()]); });
  page.on("pageerror", (e) => errors.push([phase, "page error: " + e.message]));
  page.on("requestfailed", (r) => errors.push([phase, "request failed: " + r.url()]));

  // 1. The finished job: the whole diagram, then a click on a speed loads its orbit.
  await page.goto(config.url + "/?job=" + config.finished.id, {waitUntil: "load", timeout: TIMEOUT_MS});
  await page.waitForSelector('#bifurcation[data-speeds="' + config.finished.speeds + '"]', {timeout: TIMEOUT_MS});
  await page.waitForSelector("#jobs tr.job", {timeout: TIMEOUT_MS});
  const points = await page.$eval("#bifurcation", (e) => Number(e.dataset.points));
  check(points === config.finished.points, "finished job: the diagram holds every Poincare point",
        points + " points, expected " + config.finished.points);
  const canvas = await page.$("#bifurcation canvas");
  check(canvas !== null, "the diagram is drawn (uPlot canvas)");
  const rows = await page.$$eval("#jobs tr.job", (r) => r.map((x) => x.dataset.id));
  check(rows.includes(config.finished.id) && rows.includes(config.running.id), "the jobs list shows both jobs");

  const k = config.finished.click_index;
  const at = await page.evaluate((i) => window.rotordemDashboard.speedPosition(i), k);
  check(at !== null, "speed " + k + " has a place on the diagram");
  await page.mouse.move(at.x, at.y);
  const tip = await page.$eval("#tooltip", (t) => (t.hidden ? "" : t.textContent));
  check(tip.includes("rpm") && tip.includes("regime") && tip.includes("Lyapunov"), "hover shows the speed", tip);
  await page.mouse.click(at.x, at.y);
  await page.waitForFunction(() => Number(document.getElementById("orbit").dataset.points) > 0, {timeout: TIMEOUT_MS});
  const orbit = await page.$eval("#orbit", (e) => ({points: Number(e.dataset.points), index: e.dataset.speed}));
  check(orbit.index === String(k), "the click loaded the orbit of speed " + k, orbit.points + " orbit samples");
  const section = await page.$eval("#poincare", (e) => Number(e.dataset.points));
  check(section === config.finished.points_at_click, "the Poincare section of that speed",
        section + " points, expected " + config.finished.points_at_click);
  check(errors.length === 0, "no console error while loading and clicking", JSON.stringify(errors));
  fs.mkdirSync(require_dir(config.screenshot), {recursive: true});
  await page.screenshot({path: config.screenshot, fullPage: true});
  console.log("screenshot: " + config.screenshot);

  // 2. The running job: its diagram holds exactly the points of the speeds it has fetched.
  phase = "running";
  await page.click('#jobs tr.job[data-id="' + config.running.id + '"]');
  await page.waitForFunction((id) => {
    const d = document.getElementById("bifurcation").dataset;
    return d.job === id && Number(d.since) > 0;
  }, {timeout: TIMEOUT_MS}, config.running.id);
  const seen = await page.$eval("#bifurcation", (e) => ({since: Number(e.dataset.since), points: Number(e.dataset.points)}));
  const api = await page.evaluate(async (id) => (await (await fetch("/v1/jobs/" + id + "/speeds?since=0&view=bifurcation")).json()), config.running.id);
  let expected = 0;
  for (const s of api.speeds) {
    if (s.done_seq > seen.since) continue;
    const sec = s.poincare[s.observed_element];
    for (const v of (sec ? sec.x : [])) if (v !== null && Number.isFinite(v)) expected++;
  }
  check(seen.points === expected, "running job: the diagram holds the points of the speeds finished so far",
        seen.points + " points for " + seen.since + " speeds, expected " + expected);
  check(api.complete === false || api.state !== "running", "the running job's speeds are partial", "complete " + api.complete);
  check(errors.length === 0, "no console error on the running job", JSON.stringify(errors));

  // 3. A validation error shows its JSON Pointer.
  phase = "invalid";
  await page.$eval("#editor", (e, text) => { e.value = text; }, config.invalid.document);
  await page.click("#submit");
  await page.waitForSelector("#errors li.error", {timeout: TIMEOUT_MS});
  const shown = await page.$$eval("#errors li.error", (l) => l.map((x) => x.dataset.pointer));
  check(JSON.stringify(shown) === JSON.stringify(config.invalid.pointers), "every validation error is shown at its pointer",
        shown.join(", "));
  const located = await page.$$eval("#errors li.located", (l) => l.length);
  check(located === shown.length, "each error links to its place in the editor");
  const pageErrors = errors.filter(([p, text]) => !text.includes("422"));
  check(pageErrors.length === 0, "no console error but the submission's 422", JSON.stringify(errors));
} catch (e) {
  failed = true;
  console.error(e.stack || String(e));
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);

function require_dir(path) {
  return path.slice(0, Math.max(0, path.lastIndexOf("/"))) || ".";
}
