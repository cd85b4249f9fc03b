// rotordem dashboard: the jobs of one `rotordem serve`, same origin, no build step of its own
// (uPlot is the only library; server/http/build_dashboard.cmake embeds both into the binary).
//
// Polling: GET /v1/jobs and GET /v1/jobs/{id}/speeds?since=N carry If-None-Match with the last
// ETag, so an unchanged job costs a 304 and no body; /speeds sends only the speeds finished
// since the last answer (the cursor `next_since`), so a running sweep's diagram fills in with
// each speed downloaded once.
"use strict";

const POLL_JOBS_MS = 2000;
const POLL_SPEEDS_MS = 1000;
const MAX_ORBIT_POINTS = 4000;  // samples fetched for one orbit (a stride covers the window)
const REGIME_COLOURS = {
  "period-1": "#1f77b4", "period-2": "#2ca02c", "period-3": "#17becf", "period-4": "#9467bd",
  "quasi-periodic": "#ff7f0e", "chaotic": "#d62728", "diverged": "#000000",
};
const OTHER_PERIOD_COLOUR = "#8c564b";
const UNCLASSIFIED_COLOUR = "#999999";

const $ = (id) => document.getElementById(id);

// ---- HTTP: bearer token, ETags --------------------------------------------------------------

const tokenStore = {
  get() { return localStorage.getItem("rotordem.token") || sessionStorage.getItem("rotordem.token") || ""; },
  set(token, remember) {
    localStorage.removeItem("rotordem.token");
    sessionStorage.removeItem("rotordem.token");
    if (token) (remember ? localStorage : sessionStorage).setItem("rotordem.token", token);
  },
};

const etags = new Map();   // url -> [etag, parsed body]

class ApiError extends Error {
  constructor(status, problem) {
    super(problem && (problem.detail || problem.title) || ("HTTP " + status));
    this.status = status;
    this.problem = problem;
  }
}

function headers(extra) {
  const h = Object.assign({}, extra || {});
  const token = tokenStore.get();
  if (token) h["Authorization"] = "Bearer " + token;
  return h;
}

async function problemOf(response) {
  try { return await response.json(); } catch (e) { return null; }
}

// GET a JSON resource; an unchanged one (304) returns the body of the last 200.
async function getJson(url) {
  const known = etags.get(url);
  const h = headers(known ? {"If-None-Match": known[0]} : {});
  const response = await fetch(url, {headers: h, cache: "no-store"});
  if (response.status === 304 && known) return {body: known[1], changed: false};
  if (!response.ok) {
    if (response.status === 401) setStatus("the server wants a bearer token (field above)", true);
    throw new ApiError(response.status, await problemOf(response));
  }
  const body = await response.json();
  const etag = response.headers.get("ETag");
  if (etag) etags.set(url, [etag, body]);
  return {body, changed: true};
}

async function send(method, url, body, extraHeaders) {
  const init = {method, headers: headers(Object.assign(body !== undefined ? {"Content-Type": "application/json"} : {}, extraHeaders || {}))};
  if (body !== undefined) init.body = body;
  const response = await fetch(url, init);
  const text = await response.text();
  let parsed = null;
  try { parsed = text ? JSON.parse(text) : null; } catch (e) { parsed = null; }
  if (!response.ok) throw new ApiError(response.status, parsed);
  return parsed;
}

async function download(url, filename) {
  const response = await fetch(url, {headers: headers()});
  if (!response.ok) throw new ApiError(response.status, await problemOf(response));
  const blob = await response.blob();
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

function setStatus(text, bad) {
  const s = $("status");
  s.textContent = text;
  s.classList.toggle("bad", !!bad);
}

// ---- formatting -----------------------------------------------------------------------------

function fmtSeconds(s) {
  if (s === null || s === undefined || !isFinite(s)) return "";
  if (s < 60) return Math.round(s) + " s";
  if (s < 3600) return Math.floor(s / 60) + " min " + Math.round(s % 60) + " s";
  return Math.floor(s / 3600) + " h " + Math.round((s % 3600) / 60) + " min";
}

function fmtNumber(x, digits) {
  if (x === null || x === undefined || !isFinite(x)) return "–";
  return Number(x).toPrecision(digits || 3);
}

function regimeColour(regime) {
  if (!regime) return UNCLASSIFIED_COLOUR;
  if (REGIME_COLOURS[regime]) return REGIME_COLOURS[regime];
  if (regime.startsWith("period-")) return OTHER_PERIOD_COLOUR;
  return UNCLASSIFIED_COLOUR;
}

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

// ---- jobs list ------------------------------------------------------------------------------

const state = {
  jobs: [],
  selected: null,       // job id
  speeds: new Map(),    // selected job: speed index -> speed entry (view=bifurcation)
  since: 0,
  attempt: null,
  complete: false,
  jobState: null,
  compare: null,        // {id, speeds: Map}
  speedIndex: null,     // the speed clicked
};

async function pollJobs() {
  try {
    const {body, changed} = await getJson("/v1/jobs?limit=100");
    setStatus("connected");
    if (changed) {
      state.jobs = body.jobs;
      renderJobs();
    }
  } catch (e) {
    if (!(e instanceof ApiError && e.status === 401)) setStatus("server unreachable: " + e.message, true);
  }
  setTimeout(pollJobs, POLL_JOBS_MS);
}

function renderJobs() {
  const tbody = $("jobs").querySelector("tbody");
  tbody.replaceChildren();
  for (const job of state.jobs) {
    const p = job.progress || {};
    const fraction = Math.max(0, Math.min(1, p.fraction || 0));
    const bar = el("div", {class: "bar"}, el("div", {class: "fill", style: "width:" + (100 * fraction).toFixed(1) + "%"}));
    const left = job.state === "running" || job.state === "queued"
      ? fmtSeconds(p.estimated_seconds_left) + " left" : "";
    const actions = el("td", {class: "actions"});
    if (job.state === "queued" || job.state === "running") {
      actions.append(el("button", {type: "button", title: "cancel", onclick: (ev) => { ev.stopPropagation(); act(() => send("POST", job.links.cancel)); }}, "cancel"));
    }
    if (job.state === "succeeded") {
      actions.append(el("button", {type: "button", onclick: (ev) => { ev.stopPropagation(); act(() => download(job.links.result, job.name + ".json")); }}, "JSON"));
      actions.append(el("button", {type: "button", onclick: (ev) => { ev.stopPropagation(); act(() => download(job.links.hdf5, job.name + ".h5")); }}, "HDF5"));
    }
    if (job.state === "succeeded" || job.state === "failed" || job.state === "cancelled") {
      actions.append(el("button", {type: "button", title: "delete", onclick: (ev) => {
        ev.stopPropagation();
        if (confirm("Delete job " + job.name + " and its results?")) act(() => send("DELETE", job.links.self));
      }}, "delete"));
    }
    const row = el("tr", {class: "job" + (job.id === state.selected ? " selected" : ""), "data-id": job.id,
                          onclick: () => selectJob(job.id)},
      el("td", {title: job.id}, job.name, el("br"), el("small", {}, job.id.slice(0, 8))),
      el("td", {class: "state " + job.state, title: job.error ? job.error.reason : ""}, job.state),
      el("td", {}, bar, el("small", {}, (p.speeds_done || 0) + "/" + (p.speeds_total || 0) + " speeds " + left)),
      actions);
    tbody.append(row);
  }
  const compare = $("compare");
  const current = compare.value;
  compare.replaceChildren(el("option", {value: ""}, "(none)"));
  for (const job of state.jobs) {
    if (job.id !== state.selected) compare.append(el("option", {value: job.id}, job.name + " " + job.id.slice(0, 8)));
  }
  compare.value = current;
  const job = state.jobs.find((j) => j.id === state.selected);
  if (job) renderJobInfo(job);
}

async function act(fn) {
  try {
    await fn();
    etags.delete("/v1/jobs?limit=100");
  } catch (e) {
    alert(e.message);
  }
}

function renderJobInfo(job) {
  $("job-title").textContent = job.name;
  const p = job.progress || {};
  $("job-info").textContent = job.state + " · " + (p.speeds_done || 0) + "/" + (p.speeds_total || 0) +
    " speeds" + (job.error ? " · " + job.error.reason : "");
}

// ---- the selected job's speeds --------------------------------------------------------------

let speedsTimer = null;

function selectJob(id) {
  if (state.selected === id) return;
  state.selected = id;
  state.speeds = new Map();
  state.since = 0;
  state.attempt = null;
  state.complete = false;
  state.speedIndex = null;
  $("speed-title").textContent = "Click a speed on the diagram";
  $("speed-info").replaceChildren();
  Object.assign($("bifurcation").dataset, {points: "0", speeds: "0", since: "0", job: id});
  for (const p of ["orbit", "poincare", "spectrum", "contact"]) clearPlot(p);
  renderJobs();
  if (speedsTimer) clearTimeout(speedsTimer);
  pollSpeeds();
}

async function fetchSpeeds(id, since) {
  const url = "/v1/jobs/" + id + "/speeds?since=" + since + "&view=bifurcation";
  return (await getJson(url)).body;
}

async function pollSpeeds() {
  const id = state.selected;
  if (!id) return;
  try {
    const body = await fetchSpeeds(id, state.since);
    if (id !== state.selected) return;
    if (state.attempt !== null && body.attempt !== state.attempt) {
      state.speeds = new Map();  // the job runs again from its first speed
    }
    state.attempt = body.attempt;
    for (const s of body.speeds) state.speeds.set(s.index, s);
    const grew = body.speeds.length > 0;
    state.since = body.next_since;
    state.complete = body.complete;
    state.jobState = body.state;
    if (grew || !bifurcationPlot) drawBifurcation();
    if (grew) drawWaterfall();
  } catch (e) {
    if (id !== state.selected) return;
    setStatus("speeds of " + id.slice(0, 8) + ": " + e.message, true);
  }
  if (!state.complete && id === state.selected) speedsTimer = setTimeout(pollSpeeds, POLL_SPEEDS_MS);
}

async function loadCompare(id) {
  if (!id) { state.compare = null; drawBifurcation(); return; }
  const speeds = new Map();
  let since = 0;
  for (;;) {
    const body = await fetchSpeeds(id, since);
    for (const s of body.speeds) speeds.set(s.index, s);
    if (body.next_since === since) break;
    since = body.next_since;
  }
  state.compare = {id, speeds};
  drawBifurcation();
}

// The Poincare points of a speed's observed element in units of its clearance.
function sectionPoints(speed, coordinate) {
  const scale = speed.length_scale_m;
  const section = speed.poincare && speed.poincare[speed.observed_element];
  const out = [];
  if (!section || !scale) return out;
  const values = section[coordinate] || [];
  for (const v of values) if (v !== null && isFinite(v)) out.push(v / scale);
  return out;
}

// ---- plots ----------------------------------------------------------------------------------

// A uPlot `paths` builder drawing each (x, y) of a scatter series as a dot of `radius` px
// (uPlot's scatter mode draws no markers of its own; this is its scatter demo's approach).
function dotPaths(colour, radius, hollow) {
  return (u, seriesIdx) => {
    const [xs, ys] = u.data[seriesIdx];
    const ctx = u.ctx;
    const r = radius * devicePixelRatio;
    ctx.save();
    ctx.beginPath();
    ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    ctx.clip();
    ctx.beginPath();
    for (let i = 0; i < xs.length; i++) {
      const x = u.valToPos(xs[i], "x", true);
      const y = u.valToPos(ys[i], "y", true);
      ctx.moveTo(x + r, y);
      ctx.arc(x, y, r, 0, 2 * Math.PI);
    }
    if (hollow) { ctx.strokeStyle = colour; ctx.lineWidth = devicePixelRatio; ctx.stroke(); }
    else { ctx.fillStyle = colour; ctx.fill(); }
    ctx.restore();
    return null;
  };
}

const plots = {};
let bifurcationPlot = null;

// A polyline through (x, y) in data order. uPlot's own linear paths thin dense data per pixel
// column, which assumes x increasing: an orbit (x against y) would be drawn as vertical bars.
function linePaths(colour, width) {
  return (u, seriesIdx) => {
    const [xs, ys] = u.data[seriesIdx];
    const ctx = u.ctx;
    ctx.save();
    ctx.beginPath();
    ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    ctx.clip();
    ctx.beginPath();
    for (let i = 0; i < xs.length; i++) {
      const x = u.valToPos(xs[i], "x", true);
      const y = u.valToPos(ys[i], "y", true);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.strokeStyle = colour;
    ctx.lineWidth = width * devicePixelRatio;
    ctx.stroke();
    ctx.restore();
    return null;
  };
}

function clearPlot(name) {
  if (plots[name]) { plots[name].destroy(); delete plots[name]; }
  const target = $(name);
  target.replaceChildren();
  target.dataset.points = "0";
  delete target.dataset.speed;
}

function plotWidth(target) {
  return Math.max(240, target.clientWidth || 600);
}

function sortedSpeeds(map) {
  return [...map.values()].sort((a, b) => a.rpm - b.rpm);
}

function drawBifurcation() {
  const target = $("bifurcation");
  const coordinate = $("coord").value;
  const speeds = sortedSpeeds(state.speeds);
  // One series per regime (uPlot's scatter mode: each series its own x and y arrays).
  const groups = new Map();
  let total = 0;
  for (const s of speeds) {
    const key = s.regime || "unclassified";
    if (!groups.has(key)) groups.set(key, [[], []]);
    const g = groups.get(key);
    for (const v of sectionPoints(s, coordinate)) { g[0].push(s.rpm); g[1].push(v); total++; }
  }
  const data = [null];
  const series = [{}];
  for (const [regime, xy] of groups) {
    data.push(xy);
    const colour = regimeColour(regime === "unclassified" ? null : regime);
    series.push({label: regime, stroke: colour, paths: dotPaths(colour, 1.6), points: {show: false},
                 facets: [{scale: "x", auto: true}, {scale: "y", auto: true}]});
  }
  if (state.compare) {
    const xy = [[], []];
    for (const s of sortedSpeeds(state.compare.speeds)) {
      for (const v of sectionPoints(s, coordinate)) { xy[0].push(s.rpm); xy[1].push(v); }
    }
    data.push(xy);
    series.push({label: "compare", stroke: "rgba(0,0,0,0.5)",
                 paths: dotPaths("rgba(0,0,0,0.5)", 3, true), points: {show: false},
                 facets: [{scale: "x", auto: true}, {scale: "y", auto: true}]});
  }
  target.dataset.points = String(total);
  target.dataset.speeds = String(speeds.length);
  target.dataset.since = String(state.since);
  target.dataset.job = state.selected || "";
  renderLegend(groups);
  if (bifurcationPlot) { bifurcationPlot.destroy(); bifurcationPlot = null; }
  target.replaceChildren();
  if (series.length === 1) {
    target.append(el("p", {class: "empty"}, state.selected ? "no speed finished yet" : ""));
    return;
  }
  const opts = {
    mode: 2,
    width: plotWidth(target), height: 340,
    legend: {show: false},
    cursor: {drag: {x: false, y: false}, points: {show: false}},
    scales: {x: {time: false}, y: {}},
    axes: [{label: "speed [rpm]"}, {label: coordinate + "/C (Poincaré, observed element)", size: 60}],
    series,
    hooks: {draw: [drawRegimeBand, drawSelectedSpeed]},
  };
  bifurcationPlot = new uPlot(opts, data, target);
  bifurcationPlot.over.addEventListener("mousemove", hoverBifurcation);
  bifurcationPlot.over.addEventListener("mouseleave", () => { $("tooltip").hidden = true; });
  bifurcationPlot.over.addEventListener("click", clickBifurcation);
}

function renderLegend(groups) {
  const legend = $("legend");
  legend.replaceChildren();
  for (const regime of groups.keys()) {
    legend.append(el("span", {class: "swatch", style: "background:" + regimeColour(regime === "unclassified" ? null : regime)}), regime + " ");
  }
  if (state.compare) legend.append(el("span", {class: "swatch ring"}), "compare ");
}

// The regime band: one coloured strip per speed along the bottom of the plotting area.
function drawRegimeBand(u) {
  const speeds = sortedSpeeds(state.speeds);
  if (!speeds.length) return;
  const ctx = u.ctx;
  const top = u.bbox.top + u.bbox.height - 10 * devicePixelRatio;
  ctx.save();
  for (let i = 0; i < speeds.length; i++) {
    const lo = i > 0 ? (speeds[i - 1].rpm + speeds[i].rpm) / 2 : speeds[i].rpm;
    const hi = i + 1 < speeds.length ? (speeds[i].rpm + speeds[i + 1].rpm) / 2 : speeds[i].rpm;
    const x0 = u.valToPos(lo, "x", true);
    const x1 = u.valToPos(hi, "x", true);
    ctx.fillStyle = regimeColour(speeds[i].regime);
    ctx.fillRect(x0, top, Math.max(1, x1 - x0), 10 * devicePixelRatio);
  }
  ctx.restore();
}

function drawSelectedSpeed(u) {
  const s = state.speeds.get(state.speedIndex);
  if (!s) return;
  const x = u.valToPos(s.rpm, "x", true);
  const ctx = u.ctx;
  ctx.save();
  ctx.strokeStyle = "rgba(0,0,0,0.5)";
  ctx.setLineDash([4, 4]);
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.restore();
}

function nearestSpeed(rpm) {
  let best = null;
  for (const s of state.speeds.values()) {
    if (best === null || Math.abs(s.rpm - rpm) < Math.abs(best.rpm - rpm)) best = s;
  }
  return best;
}

function hoverBifurcation(ev) {
  const u = bifurcationPlot;
  const rpm = u.posToVal(ev.offsetX, "x");
  const s = nearestSpeed(rpm);
  const tip = $("tooltip");
  if (!s) { tip.hidden = true; return; }
  const e = s.evidence || {};
  tip.replaceChildren(
    el("b", {}, fmtNumber(s.rpm, 5) + " rpm"), el("br"),
    "regime: " + (s.regime || "unclassified"), el("br"),
    "period: " + s.period + ", confidence " + fmtNumber(s.confidence, 2), el("br"),
    "Lyapunov: " + fmtNumber(e.lyapunov_per_revolution, 3) + " /rev");
  tip.hidden = false;
  const box = u.over.getBoundingClientRect();
  tip.style.left = (window.scrollX + box.left + ev.offsetX + 14) + "px";
  tip.style.top = (window.scrollY + box.top + ev.offsetY + 14) + "px";
}

function clickBifurcation(ev) {
  const s = nearestSpeed(bifurcationPlot.posToVal(ev.offsetX, "x"));
  if (s) selectSpeed(s.index);
}

// ---- one speed: orbit, section, spectrum, contact -------------------------------------------

function circle(n) {
  const x = [], y = [];
  for (let i = 0; i <= n; i++) { x.push(Math.cos(2 * Math.PI * i / n)); y.push(Math.sin(2 * Math.PI * i / n)); }
  return [x, y];
}

function squarePlot(name, xy, pointsOnly, extent) {
  clearPlot(name);
  const target = $(name);
  const size = Math.min(plotWidth(target), 360);
  const r = extent;
  const series = [{},
    {label: "clearance", stroke: "#888", paths: linePaths("#888", 1), points: {show: false}, facets: [{scale: "x", auto: false}, {scale: "y", auto: false}]},
    {label: name, stroke: "#1f77b4",
     paths: pointsOnly ? dotPaths("#1f77b4", 2.5) : linePaths("#1f77b4", 1),
     points: {show: false},
     facets: [{scale: "x", auto: false}, {scale: "y", auto: false}]}];
  plots[name] = new uPlot({
    mode: 2, width: size, height: size, legend: {show: false},
    cursor: {drag: {x: false, y: false}, points: {show: false}},
    scales: {x: {time: false, range: [-r, r]}, y: {range: [-r, r]}},
    axes: [{label: "x/C"}, {label: "y/C", size: 50}],
    series,
  }, [null, circle(180), xy], target);
  target.dataset.points = String(xy[0].length);
}

function extentOf(xy) {
  let m = 1;
  for (const a of xy) for (const v of a) m = Math.max(m, Math.abs(v));
  return 1.08 * m;
}

async function selectSpeed(index) {
  state.speedIndex = index;
  const s = state.speeds.get(index);
  if (!s) return;
  if (bifurcationPlot) bifurcationPlot.redraw(false);
  const e = s.evidence || {};
  $("speed-title").textContent = "Speed " + index + ": " + fmtNumber(s.rpm, 5) + " rpm, " + (s.regime || "unclassified");
  $("speed-info").textContent = "period " + s.period + " · confidence " + fmtNumber(s.confidence, 2) +
    " · Lyapunov " + fmtNumber(e.lyapunov_per_revolution, 3) + " /rev · observed " + s.observed_element +
    " · C = " + fmtNumber(s.length_scale_m * 1e6, 4) + " µm" + (s.classification_reason ? " · " + s.classification_reason : "");
  const scale = s.length_scale_m;
  const section = [sectionPoints(s, "x"), sectionPoints(s, "y")];
  squarePlot("poincare", section, true, extentOf(section));
  drawSpectrum(s);
  const id = state.selected;
  if (state.jobState !== "succeeded") {
    clearPlot("orbit");
    $("orbit").append(el("p", {class: "empty"}, "the orbit is read from the result file when the job has succeeded"));
    clearPlot("contact");
    $("contact").append(el("p", {class: "empty"}, "contact forces: when the job has succeeded"));
    return;
  }
  try {
    let base = "/v1/jobs/" + id + "/speeds/" + index;
    let orbit = await fetchOrbit(base, s.observed_element);
    if (!orbit) {
      // The job kept no orbit of this element (its outputs.orbit_elements): run this one speed
      // again as a job of its own that keeps it (the same document, so the same attractor for a
      // cold sweep), once per speed.
      clearPlot("orbit");
      $("orbit").append(el("p", {class: "empty"}, "the job kept no orbit of " + s.observed_element +
        ": computing it (this speed as a one-speed job)…"));
      const single = await orbitJob(id, s);
      if (id !== state.selected || index !== state.speedIndex) return;
      base = "/v1/jobs/" + single + "/speeds/0";
      orbit = await fetchOrbit(base, s.observed_element);
      if (!orbit) throw new Error("the one-speed job kept no orbit either");
    }
    if (id !== state.selected || index !== state.speedIndex) return;
    const cols = orbit.columns;
    const xy = [cols.x.values.map((v) => v / scale), cols.y.values.map((v) => v / scale)];
    squarePlot("orbit", xy, false, extentOf(xy));
    $("orbit").dataset.speed = String(index);
    await drawContact(base, s);
  } catch (err) {
    clearPlot("orbit");
    $("orbit").append(el("p", {class: "empty"}, "orbit: " + err.message));
  }
}

// The orbit of `element` at one speed (at most MAX_ORBIT_POINTS samples spread over the
// recorded window), or null when the job kept none.
async function fetchOrbit(base, element) {
  const name = encodeURIComponent(element);
  // Without `element` the probe lists every kept orbit (none: {}), so a missing one is no 404.
  const probe = (await getJson(base + "/orbit?count=1")).body;
  const series = probe.series[element];
  if (!series || !series.total) return null;
  const stride = Math.max(1, Math.ceil(series.total / MAX_ORBIT_POINTS));
  const body = (await getJson(base + "/orbit?element=" + name + "&count=" + MAX_ORBIT_POINTS + "&stride=" + stride)).body;
  return body.series[element];
}

const orbitJobs = new Map();  // "job:index" -> id of the one-speed job that kept the orbit

async function orbitJob(id, s) {
  const key = id + ":" + s.index;
  if (!orbitJobs.has(key)) {
    const document = (await getJson("/v1/jobs/" + id + "/document")).body;
    const job = JSON.parse(JSON.stringify(document));
    job.name = String(document.name || "job") + " @ " + s.rpm + " rpm (orbit)";
    job.sweep = {speeds_rpm: [s.rpm], start: "cold", direction: "up"};
    job.numerics = job.numerics || {};
    const outputs = job.numerics.outputs = job.numerics.outputs || {};
    outputs.orbit_elements = [s.observed_element];
    outputs.poincare_elements = [s.observed_element];
    outputs.contact_forces = true;
    job.analysis = Object.assign({}, job.analysis || {}, {element: s.observed_element});
    // The key makes every page (and every reload) share one such job per speed.
    const created = await send("POST", "/v1/jobs", JSON.stringify(job),
                               {"Idempotency-Key": "rotordem-dashboard-orbit-" + id + "-" + s.index});
    orbitJobs.set(key, created.id);
  }
  const single = orbitJobs.get(key);
  for (;;) {
    const job = (await getJson("/v1/jobs/" + single)).body;
    if (job.state === "succeeded") return single;
    if (job.state === "failed" || job.state === "cancelled") {
      orbitJobs.delete(key);
      throw new Error("the one-speed job " + job.state + (job.error ? ": " + job.error.reason : ""));
    }
    await new Promise((resolve) => setTimeout(resolve, 500));
  }
}

function drawSpectrum(s) {
  clearPlot("spectrum");
  const target = $("spectrum");
  const comps = ((s.evidence || {}).spectrum_components || [])
    .filter((c) => c.fraction_of_running_speed !== null && c.amplitude !== null)
    .sort((a, b) => a.fraction_of_running_speed - b.fraction_of_running_speed);
  if (!comps.length) { target.append(el("p", {class: "empty"}, "no spectral components")); return; }
  const xs = comps.map((c) => c.fraction_of_running_speed);
  const ys = comps.map((c) => c.amplitude);
  const stems = (u) => {
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = "#1f77b4";
    ctx.lineWidth = 2 * devicePixelRatio;
    ctx.fillStyle = "#333";
    ctx.font = (10 * devicePixelRatio) + "px sans-serif";
    const y0 = u.valToPos(0, "y", true);
    const top = Math.max(...ys);
    comps.forEach((c, i) => {
      const x = u.valToPos(xs[i], "x", true);
      const y = u.valToPos(ys[i], "y", true);
      ctx.beginPath(); ctx.moveTo(x, y0); ctx.lineTo(x, y); ctx.stroke();
      if (ys[i] > 0.05 * top) ctx.fillText(c.label, x + 3, y - 3);
    });
    ctx.restore();
  };
  const maxX = Math.max(1.5, ...xs) * 1.1;
  plots.spectrum = new uPlot({
    width: plotWidth(target), height: 220, legend: {show: false},
    cursor: {drag: {x: false, y: false}},
    scales: {x: {time: false, range: [0, maxX]}, y: {range: (u, lo, hi) => [0, hi * 1.15]}},
    axes: [{label: "frequency / running speed"}, {label: "amplitude (of x/C)", size: 60}],
    series: [{}, {label: "amplitude", stroke: "#1f77b4", paths: () => null, points: {show: true, size: 6}}],
    hooks: {draw: [stems]},
  }, [xs, ys], target);
}

async function drawContact(base, s) {
  clearPlot("contact");
  const target = $("contact");
  const rub = ((s.run || {}).rub || []).filter((r) => r.impacts > 0 || r.contact_time_fraction > 0);
  if (!rub.length) { target.append(el("p", {class: "empty"}, "no rub at this speed")); return; }
  const name = rub[0].name;
  const probe = (await getJson(base + "/contact-forces?element=" + encodeURIComponent(name) + "&count=1")).body;
  const series = probe.series[name];
  if (!series) { target.append(el("p", {class: "empty"}, "contact forces were not recorded (outputs.contact_forces)")); return; }
  const stride = Math.max(1, Math.ceil(series.total / MAX_ORBIT_POINTS));
  const body = (await getJson(base + "/contact-forces?element=" + encodeURIComponent(name) + "&count=" + MAX_ORBIT_POINTS + "&stride=" + stride)).body;
  const cols = body.series[name].columns;
  const t = cols.t.values, f = cols.normal_force.values, phase = cols.phase ? cols.phase.values : null;
  const impacts = f.map((v, i) => (phase ? (phase[i] > 0 && (i === 0 || phase[i - 1] === 0)) : (v > 0 && (i === 0 || f[i - 1] <= 0))) ? v : null);
  plots.contact = new uPlot({
    width: plotWidth(target), height: 220, legend: {show: true},
    scales: {x: {time: false}},
    axes: [{label: "t [s]"}, {label: "normal force [N] (" + name + ")", size: 70}],
    series: [{label: "t"}, {label: "normal force", stroke: "#d62728", width: 1, points: {show: false}},
             {label: "impact", stroke: "#000", paths: () => null, points: {show: true, size: 7, fill: "#ffbf00"}}],
  }, [t, f, impacts], target);
  target.dataset.points = String(t.length);
}

// The spectrum of every speed at once: frequency (multiples of running speed) against speed,
// the marker's shade the amplitude relative to the largest component at that speed.
function drawWaterfall() {
  clearPlot("waterfall");
  const target = $("waterfall");
  const speeds = sortedSpeeds(state.speeds);
  const xs = [], ys = [];
  const bands = [[[], []], [[], []], [[], []]];  // strong, medium, weak
  for (const s of speeds) {
    const comps = ((s.evidence || {}).spectrum_components || []).filter((c) => c.amplitude !== null && c.fraction_of_running_speed !== null);
    const top = Math.max(0, ...comps.map((c) => c.amplitude));
    for (const c of comps) {
      const r = top > 0 ? c.amplitude / top : 0;
      const b = r > 0.5 ? 0 : r > 0.1 ? 1 : 2;
      bands[b][0].push(s.rpm); bands[b][1].push(c.fraction_of_running_speed);
      xs.push(s.rpm); ys.push(c.fraction_of_running_speed);
    }
  }
  if (!xs.length) return;
  const shades = ["rgba(31,119,180,1)", "rgba(31,119,180,0.55)", "rgba(31,119,180,0.2)"];
  const labels = [">50% of the largest", "10-50%", "<10%"];
  plots.waterfall = new uPlot({
    mode: 2, width: plotWidth(target), height: 220, legend: {show: false},
    cursor: {drag: {x: false, y: false}, points: {show: false}},
    scales: {x: {time: false}, y: {}},
    axes: [{label: "speed [rpm]"}, {label: "f / running speed", size: 60}],
    series: [{}, ...bands.map((_, i) => ({label: labels[i], stroke: shades[i], paths: dotPaths(shades[i], 2.2),
                                          points: {show: false},
                                          facets: [{scale: "x", auto: true}, {scale: "y", auto: true}]}))],
  }, [null, ...bands], target);
}

// ---- submit: examples, upload, errors at their JSON Pointer ---------------------------------

// Where each JSON Pointer's value starts and ends in `text` ({pointer: [start, end]}), from a
// small scanner of the JSON grammar (the textarea shows the error where it is).
function pointerOffsets(text) {
  const out = {};
  let i = 0;
  const ws = () => { while (i < text.length && " \t\r\n".includes(text[i])) i++; };
  const str = () => {
    const start = i++;
    while (i < text.length && text[i] !== '"') i += text[i] === "\\" ? 2 : 1;
    i++;
    return JSON.parse(text.slice(start, i));
  };
  const esc = (k) => String(k).replace(/~/g, "~0").replace(/\//g, "~1");
  const value = (pointer) => {
    ws();
    const start = i;
    if (text[i] === "{") {
      i++; ws();
      if (text[i] === "}") { i++; }
      else {
        for (;;) {
          ws();
          const keyStart = i;
          const key = str();
          out[pointer + "/" + esc(key) + "#key"] = [keyStart, i];
          ws(); i++;  // ':'
          value(pointer + "/" + esc(key));
          ws();
          if (text[i] === ",") { i++; continue; }
          i++; break;
        }
      }
    } else if (text[i] === "[") {
      i++; ws();
      if (text[i] === "]") { i++; }
      else {
        for (let k = 0; ; k++) {
          value(pointer + "/" + k);
          ws();
          if (text[i] === ",") { i++; continue; }
          i++; break;
        }
      }
    } else if (text[i] === '"') {
      str();
    } else {
      while (i < text.length && !",]} \t\r\n".includes(text[i])) i++;
    }
    out[pointer] = [start, i];
  };
  try { value(""); } catch (e) { /* a partial map is still useful */ }
  return out;
}

function showErrors(errors, text) {
  const list = $("errors");
  list.replaceChildren();
  const offsets = pointerOffsets(text);
  for (const e of errors) {
    const pointer = e.pointer === undefined ? "" : e.pointer;
    // An unknown member is reported at its own pointer; a missing one at its parent's.
    let range = offsets[pointer + "#key"] || offsets[pointer];
    let shown = pointer;
    while (!range && shown) { shown = shown.slice(0, shown.lastIndexOf("/")); range = offsets[shown]; }
    const item = el("li", {class: "error", "data-pointer": pointer},
      el("code", {class: "pointer"}, pointer || "(document)"), " ", e.message);
    if (range) {
      item.addEventListener("click", () => {
        const editor = $("editor");
        editor.focus();
        editor.setSelectionRange(range[0], range[1]);
        const line = text.slice(0, range[0]).split("\n").length;
        editor.scrollTop = Math.max(0, (line - 3) * 16);
      });
      item.classList.add("located");
    }
    list.append(item);
  }
}

async function loadExamples() {
  try {
    const {body} = await getJson("/v1/examples");
    const select = $("example");
    for (const ex of body.examples) {
      if (ex.kind !== "job") continue;
      select.append(el("option", {value: ex.links.self}, ex.title + (ex.description ? " — " + ex.description.slice(0, 60) : "")));
    }
  } catch (e) { /* the list stays empty; uploads still work */ }
}

async function submitJob() {
  const text = $("editor").value;
  const status = $("submit-status");
  $("errors").replaceChildren();
  status.textContent = "submitting…";
  try {
    const job = await send("POST", "/v1/jobs", text);
    status.textContent = "submitted as " + job.id.slice(0, 8);
    etags.delete("/v1/jobs?limit=100");
    selectJob(job.id);
  } catch (e) {
    status.textContent = e.message;
    const p = e.problem || {};
    const errors = p.errors || [];
    if (errors.length) showErrors(errors.map((x) => ({pointer: x.pointer, message: x.message})), text);
  }
}

function init() {
  $("token").value = tokenStore.get();
  $("token-remember").checked = !!localStorage.getItem("rotordem.token");
  $("token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    tokenStore.set($("token").value.trim(), $("token-remember").checked);
    etags.clear();
    setStatus("token set");
  });
  $("example").addEventListener("change", async (ev) => {
    if (!ev.target.value) return;
    const response = await fetch(ev.target.value, {headers: headers()});
    $("editor").value = await response.text();
    $("errors").replaceChildren();
  });
  $("upload").addEventListener("change", async (ev) => {
    const file = ev.target.files[0];
    if (file) { $("editor").value = await file.text(); $("errors").replaceChildren(); }
  });
  $("submit").addEventListener("click", submitJob);
  $("coord").addEventListener("change", drawBifurcation);
  $("compare").addEventListener("change", (ev) => loadCompare(ev.target.value).catch((e) => alert(e.message)));
  window.addEventListener("resize", () => { if (state.selected) drawBifurcation(); });
  loadExamples();
  pollJobs();
  const wanted = new URLSearchParams(location.search).get("job");
  if (wanted) selectJob(wanted);
}

// Where speed `index` is on the diagram, in client pixels (the browser test clicks there).
function speedPosition(index) {
  const s = state.speeds.get(index);
  if (!s || !bifurcationPlot) return null;
  const box = bifurcationPlot.over.getBoundingClientRect();
  return {x: box.left + bifurcationPlot.valToPos(s.rpm, "x"), y: box.top + box.height / 2};
}

window.rotordemDashboard = {state, selectJob, selectSpeed, speedPosition};
init();
