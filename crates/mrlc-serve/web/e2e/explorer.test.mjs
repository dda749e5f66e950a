// End-to-end test of the explorer page in a real browser: Debian's chromium
// driven by playwright-core (which never downloads a browser). The server
// must be running at MRLC_URL (scripts/browser-e2e.sh starts it).
//
//   MRLC_URL          the server, default http://127.0.0.1:8050
//   CHROMIUM          the browser, default /usr/bin/chromium
//   MRLC_SCREENSHOTS  folder for the page's screenshots (optional)
//   MRLC_TIMINGS      file for the measured redraw times, JSON (optional)
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { chromium } from "playwright-core";

const BASE = (process.env.MRLC_URL || "http://127.0.0.1:8050").replace(/\/$/, "");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
const SHOTS = process.env.MRLC_SCREENSHOTS;

// Headless, no sandbox (root in CI), and quiet on the network: no updates,
// sync, metrics, safe-browsing or other background requests.
const ARGS = [
  "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
  "--no-first-run", "--no-default-browser-check", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--disable-default-apps",
  "--disable-extensions", "--disable-domain-reliability", "--metrics-recording-only",
  "--disable-client-side-phishing-detection", "--disable-features=Translate,OptimizationHints,MediaRouter",
  "--mute-audio",
];

const median = (a) => { const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; };

async function renders(page) {
  return page.evaluate(() => Number(document.body.dataset.renders || 0));
}

// Drags the kd slider's thumb to the position of `kd`; waits for the
// redraw the move causes and returns the page's slider-to-redraw time, ms.
async function dragKdTo(page, kd) {
  const before = await renders(page);
  const box = await page.locator("#slider-kd").boundingBox();
  // The page's kd slider: linear from 0 to max(0.08, 2 × the preset's kd).
  const [lo, hi] = await page.evaluate(() => [0, Math.max(0.08, 2 * (window.mrlc.base.kd || 0))]);
  const thumb = 8; // half the thumb: the track's usable ends
  const x = box.x + thumb + ((kd - lo) / (hi - lo)) * (box.width - 2 * thumb);
  await page.mouse.move(x, box.y + box.height / 2, { steps: 2 });
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, before, { timeout: 15000 });
  return page.evaluate(() => Number(document.body.dataset.lastRenderMs));
}

// Counts the non-background pixels of every canvas in a figure.
async function inkedPixels(page, id) {
  return page.evaluate((id) => {
    let inked = 0;
    for (const canvas of document.querySelectorAll(`#${id} canvas`)) {
      const ctx = canvas.getContext("2d");
      const d = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
      for (let i = 3; i < d.length; i += 4) if (d[i] > 0) inked++;
    }
    return inked;
  }, id);
}

// The margins row of `key` as shown, and the number at its start.
async function margin(page, key) {
  const text = await page.locator(`#margin-${key}`).textContent();
  return { text, value: Number(text.replace("× ", "").replace("−", "-").split(" ")[0]) };
}

// The Nyquist figure: drawn, with `n` labelled intersections.
async function checkNyquist(page, n) {
  assert.ok(await inkedPixels(page, "fig-nyquist") > 2000, "fig-nyquist is drawn");
  assert.equal(await page.locator("#fig-nyquist").getAttribute("data-intersections"), String(n));
  const labels = await page.locator("#nyquist-legend .intersection").allTextContents();
  assert.equal(labels.length, n);
  for (const l of labels) assert.match(l, /A = [0-9.]+ rad, f = [0-9.]+ Hz, (stable|unstable)/);
  return labels;
}

// Waits for a complete map asked for after `after` maps (the page
// recomputes it a moment after a non-gain control changes).
async function waitForMap(page, after = 0) {
  await page.waitForFunction((after) => {
    const m = window.mrlc.map;
    return m && m.gen > after && m.gen === window.mrlc.mapGen && m.end && m.end.complete;
  }, after, { timeout: 120000 });
}

// A page of the server that refuses any request off it (the page must
// work offline) and records page errors.
async function openPage(browser) {
  const page = await browser.newPage({ viewport: { width: 1680, height: 1250 } });
  const seen = { foreign: [], errors: [] };
  await page.route("**/*", (route) => {
    const url = route.request().url();
    if (url.startsWith(BASE + "/")) return route.continue();
    seen.foreign.push(url);
    return route.abort();
  });
  page.on("pageerror", (e) => seen.errors.push(e.message));
  page.on("console", (m) => { if (m.type() === "error") seen.errors.push(m.text()); });
  await page.goto(BASE + "/");
  await page.waitForFunction(() => Number(document.body.dataset.renders) >= 1, null, { timeout: 30000 });
  await waitForMap(page);
  return { page, seen };
}

async function shot(page, name) {
  if (!SHOTS) return;
  mkdirSync(SHOTS, { recursive: true });
  await page.screenshot({ path: join(SHOTS, name), fullPage: true });
}

// The paper preset at kp = 0.5, kd = 0: a limit cycle (Fig. 11).
async function checkLimitCycle(page) {
  const first = await page.evaluate(() => ({
    cls: document.getElementById("class").dataset.class,
    amplitude: Number(document.getElementById("amplitude").dataset.value),
    kdMin: window.mrlc.bound.kdMin,
    samples: Number(document.body.dataset.samples),
    unsaturatedShown: [...document.querySelectorAll("#fig-current .u-legend .u-series:not(.u-off)")]
      .some((e) => /before the limit/.test(e.textContent)),
  }));
  assert.equal(first.cls, "limit_cycle");
  assert.ok(first.amplitude > 1, `the cycle's amplitude ${first.amplitude} rad`);
  // A 100 s run at 100 Hz: 10 001 samples drawn.
  assert.equal(first.samples, 10001);
  for (const id of ["fig-time", "fig-phase", "fig-current", "fig-map"]) {
    assert.ok(await inkedPixels(page, id) > 2000, `${id} is drawn`);
  }
  assert.equal(await page.locator("#fig-map").getAttribute("data-points"), "525");
  // The Nyquist plot: one stable intersection, the cycle of harmonic
  // balance with the frozen field (0.197 Hz simulated, docs/validation.md).
  const [cycle] = await checkNyquist(page, 1);
  assert.match(cycle, /stable/);
  const f = Number(cycle.match(/f = ([0-9.]+) Hz/)[1]);
  assert.ok(Math.abs(f / 0.197 - 1) < 0.05, `the intersection's ${f} Hz`);
  // The margins at kd = 0: the linearised loop is unstable, the phase margin negative.
  assert.match((await margin(page, "stable")).text, /^unstable/);
  const pm0 = await margin(page, "phase_margin_deg");
  assert.ok(pm0.value < 0 && / °$/.test(pm0.text), `phase margin at kd = 0: ${pm0.text}`);
  await shot(page, "serve-limit-cycle.png");
  return first;
}

// Drags kd from 0 across kd_min (0.0238 A·s/rad at kp = 0.5) to 0.04,
// timing each move's redraw, and checks the converged side.
async function dragAcrossKdMin(page, first) {
  await page.locator("#slider-kd").hover();
  const box = await page.locator("#slider-kd").boundingBox();
  await page.mouse.move(box.x + 8, box.y + box.height / 2);
  await page.mouse.down();
  const times = [];
  for (let i = 1; i <= 16; i++) times.push(await dragKdTo(page, (0.04 * i) / 16));
  await page.mouse.up();
  const after = await page.evaluate(() => ({
    cls: document.getElementById("class").dataset.class,
    amplitude: document.getElementById("amplitude").dataset.value,
    kd: window.mrlc.values.kd,
    side: document.getElementById("side").textContent,
  }));
  assert.ok(after.kd > first.kdMin, `kd = ${after.kd} is past kd_min = ${first.kdMin}`);
  assert.equal(after.cls, "converged");
  assert.notEqual(Number(after.amplitude || 0), first.amplitude);
  assert.match(after.side, /cycle-free/);
  for (const id of ["fig-time", "fig-phase", "fig-current", "fig-map"]) {
    assert.ok(await inkedPixels(page, id) > 2000, `${id} is drawn after the move`);
  }
  await checkStableMargins(page);
  await shot(page, "serve-converged.png");
  return times;
}

// Past kd_min: no intersection, and margins with numbers and units.
async function checkStableMargins(page) {
  await checkNyquist(page, 0);
  assert.match((await margin(page, "stable")).text, /^stable/);
  const pm = await margin(page, "phase_margin_deg"), gm = await margin(page, "gain_margin");
  const dm = await margin(page, "delay_margin_s"), zeta = await margin(page, "damping_ratio");
  assert.ok(pm.value > 0 && / °$/.test(pm.text), `phase margin ${pm.text}`);
  assert.ok(gm.value > 1 && /dB\)$/.test(gm.text), `gain margin ${gm.text}`);
  assert.ok(dm.value > 0 && / s$/.test(dm.text), `delay margin ${dm.text}`);
  assert.ok(zeta.value > 0 && zeta.value < 1, `damping ratio ${zeta.text}`);
}

function reportTimes(times) {
  const report = {
    moves: times.length,
    median_ms: median(times),
    max_ms: Math.max(...times),
    all_ms: times.map((t) => Number(t.toFixed(1))),
  };
  console.log(`slider move -> redraw (100 s run, 10 001 samples): median ${report.median_ms.toFixed(1)} ms, max ${report.max_ms.toFixed(1)} ms over ${report.moves} moves`);
  if (process.env.MRLC_TIMINGS) writeFileSync(process.env.MRLC_TIMINGS, JSON.stringify(report, null, 2) + "\n");
}

// Clicking the map sets the gains: back into the cycle region.
async function clickIntoCycle(page) {
  const map = await page.locator("#fig-map .u-over").boundingBox();
  const before = await renders(page);
  await page.mouse.click(map.x + map.width * 0.75, map.y + map.height * 0.9);
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, before);
  const clicked = await page.evaluate(() => ({ kp: window.mrlc.values.kp, kd: window.mrlc.values.kd,
    cls: document.getElementById("class").dataset.class }));
  assert.ok(clicked.kp > 0.7 && clicked.kd < 0.01, `clicked at kp ${clicked.kp}, kd ${clicked.kd}`);
  assert.equal(clicked.cls, "limit_cycle");
}

// Sets a control through its number box and waits for the redraw.
async function setNumber(page, key, value) {
  const box = page.locator(`#number-${key.replace(".", "\\.")}`);
  await box.fill(String(value));
  const n = await renders(page);
  await box.dispatchEvent("change");
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, n);
}

// Picks a family in the controller select and waits for the redraw.
async function pick(page, kind) {
  const n = await renders(page);
  await page.locator("#controller-kind").selectOption(kind);
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, n);
}

// What the page shows of the run, the bounds and the map.
async function verdict(page) {
  return page.evaluate(() => ({
    cls: document.getElementById("class").dataset.class,
    side: document.getElementById("side").textContent,
    kdMin: window.mrlc.bound.kdMin,
    kiMaxShown: !document.getElementById("ki-max-row").hidden,
    kiMax: Number(document.getElementById("ki-max").dataset.value),
    boundary: JSON.stringify(window.mrlc.map.header.boundary),
    mapSettings: window.mrlc.map.header.settings,
    states: document.getElementById("controller-figure").hidden ? "" : document.getElementById("controller-figure").dataset.states,
    csv: document.getElementById("download-csv").getAttribute("href"),
    samples: Number(document.body.dataset.samples),
  }));
}

// The controller picker on the paper preset at kp = 0.5, kd = 0.03 (a
// cycle-free PD): a PID with ki above ki_max = 0.009713 A/(rad·s)
// (docs/design.md, the exact Hurwitz edge) moves the point to the cycle
// side and the map's boundary with it; the PD again gives the old answers.
async function controllerPicker(page) {
  await setNumber(page, "kp", 0.5);
  await setNumber(page, "kd", 0.03);
  await waitForMap(page);
  const pd = await verdict(page);
  assert.equal(pd.cls, "converged");
  assert.match(pd.side, /^cycle-free side/);
  assert.ok(!pd.kiMaxShown, "no ki_max for the PD");
  assert.equal(pd.states, "", "no controller states for the PD");
  assert.doesNotMatch(pd.csv, /controller\.kind/);

  let maps = await page.evaluate(() => window.mrlc.mapGen);
  await pick(page, "pid");
  assert.ok(await page.locator("#control-controller\\.ki_a_per_rad_s").isVisible(), "the PID's ki is shown");
  assert.ok(await page.locator("#control-controller\\.lead_zero_s").isHidden(), "the lead–lag's keys are not");
  await setNumber(page, "controller.ki_a_per_rad_s", 0.012);
  await waitForMap(page, maps);
  const pid = await verdict(page);
  assert.ok(pid.kiMaxShown, "ki_max shown for the PID");
  assert.ok(Math.abs(pid.kiMax / 0.009713 - 1) < 1e-3, `ki_max ${pid.kiMax}`);
  assert.match(pid.side, /^limit-cycle side/);
  assert.match(pid.side, /ki_max −2\d %/);
  assert.notEqual(pid.cls, "converged");
  assert.ok(pid.kdMin > 0.03, `the PID's kd_min ${pid.kdMin} is past kd = 0.03`);
  assert.notEqual(pid.boundary, pd.boundary, "the map's boundary is the PID's");
  assert.deepEqual(pid.mapSettings, ["controller.kind=pid", "controller.ki_a_per_rad_s=0.012"]);
  assert.match(pid.csv, /set=controller\.kind%3Dpid&set=controller\.ki_a_per_rad_s%3D0\.012/);
  // The run's integrator drawn, and the command before the limit beside the current.
  assert.equal(pid.states, "integral_rad_s");
  assert.ok(await inkedPixels(page, "fig-controller") > 2000, "fig-controller is drawn");
  const shown = await page.evaluate(() => [...document.querySelectorAll("#fig-current .u-legend .u-series")]
    .map((e) => `${e.classList.contains("u-off") ? "off" : "on"} ${e.textContent.trim()}`));
  assert.ok(shown.includes("on command before the limit (A)"), JSON.stringify(shown));
  assert.ok(!pd.unsaturatedShown, "the PD's current figure has no command before the limit");
  await shot(page, "serve-pid.png");

  maps = await page.evaluate(() => window.mrlc.mapGen);
  await pick(page, "pd");
  await waitForMap(page, maps);
  const back = await verdict(page);
  assert.equal(back.cls, pd.cls);
  assert.equal(back.side, pd.side);
  assert.equal(back.kdMin, pd.kdMin);
  assert.equal(back.boundary, pd.boundary, "the PD's boundary again");
  assert.equal(back.csv, pd.csv, "the PD's query again");
  assert.ok(!back.kiMaxShown);
  assert.equal(back.states, "");
  assert.ok(!back.unsaturatedShown);
  assert.equal(back.samples, 10001);
}

// The load controls (docs/loads.md) on the PD at kp = 0.5, kd = 0.03:
// stiction holds the link still inside its dead band (tests/friction.rs),
// the run reports it, every query carries the load, and 0 leaves it out.
async function loadControls(page) {
  const before = await verdict(page);
  let maps = await page.evaluate(() => window.mrlc.mapGen);
  await setNumber(page, "load.coulomb_friction_n_m", 0.03);
  await setNumber(page, "load.stiction_n_m", 0.05);
  await waitForMap(page, maps);
  const stuck = await verdict(page);
  assert.equal(stuck.cls, "converged");
  // The sticks the trajectory answers with: counted and shaded.
  const shaded = await page.evaluate(() => ({
    row: document.getElementById("stuck-row").hidden ? "" : document.getElementById("stuck").textContent,
    intervals: Number(document.getElementById("fig-time").dataset.stuck),
  }));
  assert.match(shaded.row, /^\d+ time\(s\), [0-9.]+ s in all \(shaded\)$/);
  assert.ok(shaded.intervals >= 1, `${shaded.intervals} sticks`);
  await shot(page, "serve-stuck.png");
  assert.match(stuck.csv, /set=load\.coulomb_friction_n_m%3D0\.03&set=load\.stiction_n_m%3D0\.05/);
  assert.deepEqual(stuck.mapSettings, ["load.coulomb_friction_n_m=0.03", "load.stiction_n_m=0.05"]);
  maps = await page.evaluate(() => window.mrlc.mapGen);
  await setNumber(page, "load.stiction_n_m", 0);
  await setNumber(page, "load.coulomb_friction_n_m", 0);
  await waitForMap(page, maps);
  const back = await verdict(page);
  assert.equal(back.csv, before.csv, "no load in the query again");
  assert.equal(back.cls, before.cls);
}

// Types `value` into a reference field and waits for the redraw.
async function setReference(page, field, value) {
  const box = page.locator(`#reference-${field}`);
  await box.fill(String(value));
  const n = await renders(page);
  await box.dispatchEvent("change");
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, n);
}

// Picks a reference kind and waits for the redraw.
async function pickReference(page, kind) {
  const n = await renders(page);
  await page.locator("#reference-kind").selectOption(kind);
  await page.waitForFunction((n) => Number(document.body.dataset.renders) > n, n);
}

// What the page shows of the tracking report and the time response.
async function tracking(page) {
  return page.evaluate(() => ({
    shown: !document.getElementById("tracking-box").hidden,
    cls: document.getElementById("tracking-class").dataset.class,
    rms: document.getElementById("tracking-rms").textContent,
    rmsValue: Number(document.getElementById("tracking-rms").dataset.value),
    peak: document.getElementById("tracking-peak").textContent,
    cycle: document.getElementById("tracking-cycle").textContent,
    reason: document.getElementById("tracking-reason").textContent,
    status: document.getElementById("status").textContent,
    plotTracks: document.getElementById("fig-time").dataset.tracking,
    samples: Number(document.body.dataset.samples),
    csv: document.getElementById("download-csv").getAttribute("href"),
  }));
}

// The reference picker (docs/references.md) on the PD at kp = 0.5, kd =
// 0.03: a sine's tracking report appears with its numbers, θ_ref and the
// error drawn; a negative frequency and NaN show the API's error and
// clear the run, never the last run's plot; "none" is the free response again.
async function referencePicker(page) {
  const before = await verdict(page);
  await pickReference(page, "sine");
  const sine = await tracking(page);
  assert.ok(sine.shown, "the tracking report is shown");
  assert.ok(["tracking", "tracking_with_cycle", "entrained"].includes(sine.cls), `class ${sine.cls}`);
  assert.ok(sine.rmsValue > 0 && / rad$/.test(sine.rms) && / rad$/.test(sine.peak), `rms ${sine.rms}, peak ${sine.peak}`);
  if (sine.cls !== "tracking") assert.match(sine.cycle, /Hz, amplitude [0-9.e-]+ rad/);
  assert.ok(sine.reason.length > 20, sine.reason);
  assert.equal(sine.plotTracks, "yes");
  assert.equal(sine.samples, 10001);
  assert.match(sine.csv, /reference=sine%3A0%2C0\.1%2C0\.3%2C0/);
  assert.ok(await inkedPixels(page, "fig-time") > 2000, "fig-time is drawn with the reference");
  await shot(page, "serve-sine-reference.png");
  for (const [value, words] of [["-1", /sine frequency_hz = -1 is out of range/], ["NaN", /sine frequency_hz = NaN is out of range/]]) {
    await setReference(page, "sine-frequency", value);
    const bad = await tracking(page);
    assert.match(bad.status, words);
    assert.equal(bad.cls, "refused");
    assert.match(bad.reason, words);
    assert.equal(bad.samples, 0, "the refused run's figures are cleared");
  }
  await setReference(page, "sine-frequency", "0.3");
  assert.equal((await tracking(page)).cls, sine.cls, "the same report again");
  await pickReference(page, "none");
  const none = await tracking(page);
  assert.ok(!none.shown && none.plotTracks === "no" && none.status === "");
  const back = await verdict(page);
  assert.equal(back.csv, before.csv, "no reference in the query again");
  assert.equal(back.cls, before.cls);
}

// The sampled loop: 5 ms sampling with a 5 ms delay.
async function sampledLoop(page) {
  const maps = await page.evaluate(() => window.mrlc.mapGen);
  await page.locator("#sampled").check();
  await setNumber(page, "controller.sample_period_s", 0.005);
  await setNumber(page, "controller.delay_s", 0.005);
  await waitForMap(page, maps);
  assert.match(await page.locator("#boundary-kind").textContent(), /sampled/);
  assert.equal(await page.evaluate(() => window.mrlc.map.header.exact_boundary), "sampled_discrete");
  assert.ok(await inkedPixels(page, "fig-nyquist") > 2000, "fig-nyquist is drawn for the sampled loop");
  assert.match((await margin(page, "stable")).text, /\(sampled\)$/);
  await shot(page, "serve-sampled.png");
  // A sine above the 100 Hz Nyquist frequency of 5 ms sampling is refused by the API.
  await pickReference(page, "sine");
  await setReference(page, "sine-frequency", "150");
  const fast = await tracking(page);
  assert.match(fast.status, /sine frequency_hz = 150 is out of range: allowed < 100 Hz, the Nyquist frequency/);
  assert.equal(fast.cls, "refused");
  assert.equal(fast.samples, 0);
  await setReference(page, "sine-frequency", "0.3");
  await pickReference(page, "none");
}

// A sampled preset loaded from its TOML, then its rig left out with the
// "sampled" box: the continuous loop's boundary and map.
async function rigToContinuous(page) {
  const toml = await page.evaluate(async (base) => (await fetch(base + "/api/preset?preset=paper-rig&format=toml")).text(), BASE);
  let maps = await page.evaluate(() => window.mrlc.mapGen);
  await page.locator("#load-toml").setInputFiles({ name: "paper-rig.toml", mimeType: "text/plain", buffer: Buffer.from(toml) });
  await page.waitForFunction(() => window.mrlc.baseSampled === true);
  await waitForMap(page, maps);
  assert.match(await page.locator("#boundary-kind").textContent(), /sampled/);
  assert.ok(await page.locator("#sampled").isChecked() && await page.locator("#sampled").isEnabled());
  maps = await page.evaluate(() => window.mrlc.mapGen);
  await page.locator("#sampled").uncheck();
  await waitForMap(page, maps);
  assert.doesNotMatch(await page.locator("#boundary-kind").textContent(), /sampled/);
  assert.match(await page.locator("#controls-note").textContent(), /rig .* is left out/);
}

// kp = 0: no position feedback, no margins (the bound answers 422); the
// page shows why and still the one-gain bounds.
async function noMarginsAtKpZero(page) {
  await setNumber(page, "kp", 0);
  assert.match(await page.locator("#margins-none").textContent(), /kp = 0 A\/rad/);
  assert.match(await page.locator("#kp-max").textContent(), /^[0-9.]+ A\/rad$/);
}

test("the explorer loads, crosses the kd boundary and redraws", { timeout: 300000 }, async () => {
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ARGS });
  try {
    const { page, seen } = await openPage(browser);
    const first = await checkLimitCycle(page);
    reportTimes(await dragAcrossKdMin(page, first));
    await clickIntoCycle(page);
    await controllerPicker(page);
    await loadControls(page);
    await referencePicker(page);
    await sampledLoop(page);
    await rigToContinuous(page);
    assert.deepEqual(seen.foreign, [], "no request leaves the server");
    // The three references refused on purpose (−1 Hz, NaN, above Nyquist) are the API's 400s.
    const refused = (e) => /status of 400/.test(e);
    assert.equal(seen.errors.filter(refused).length, 3, "the refused references' 400s");
    assert.deepEqual(seen.errors.filter((e) => !refused(e)), [], "no page errors");
    await noMarginsAtKpZero(page);
    assert.deepEqual(seen.errors.filter((e) => !refused(e) && !/status of 422/.test(e)), [], "no page errors but the 422 at kp = 0");
  } finally {
    await browser.close();
  }
});
