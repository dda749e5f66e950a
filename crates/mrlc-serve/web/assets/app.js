// The mrlc explorer page: controls -> the JSON API -> uPlot figures.
// Every number shown comes from the API's report records (the keys of the
// CLI's --json); nothing is computed here but what is drawn.
"use strict";

// The controls: a key of the one vocabulary (`mrlc preset keys`), or a gain.
// Gains are linear sliders; the physical values are logarithmic, a decade
// either side of the preset's value.
const CONTROLS = [
  { key: "kp", label: "kp, proportional gain", unit: "A/rad", lin: [0, 2], step: 0.005 },
  { key: "kd", label: "kd, derivative gain", unit: "A·s/rad", lin: [0, 0.08], step: 0.0002 },
  { key: "magnetic.time_constant_s", label: "τ_T, magnetic time constant (k_T held)", unit: "s", span: 10 },
  { key: "fluid.viscosity_pa_s", label: "η, fluid viscosity", unit: "Pa·s", span: 10 },
  { key: "link.link_inertia_kg_m2", label: "link inertia", unit: "kg·m²", span: 10 },
  { key: "link.gear_ratio", label: "G, gear ratio", unit: "", span: 10 },
  { key: "motor.speed_rad_s", label: "θ̇_m, motor speed", unit: "rad/s", span: 10 },
  { key: "controller.sample_period_s", label: "Ts, controller sample period", unit: "s", log: [1e-4, 0.05], sampled: true, fallback: 0.001 },
  { key: "controller.delay_s", label: "d, controller delay", unit: "s", lin: [0, 0.02], step: 0.0001, sampled: true, fallback: 0 },
];
// The controller picker (docs/serve.md): a family (`controller.kind`) and
// its own keys, shown for that family only. `start` is the value a family
// starts from when the preset has none (docs/design.md's PID and lead);
// `absent` is the value that means what leaving the key out means (sent
// only when the preset has the key).
// The transfer function is left out: the page's map sweeps kp and kd,
// which a C(s) does not use.
const FAMILIES = [
  { kind: "pd", label: "PD (the paper's law)" },
  { kind: "pid", label: "PID" },
  { kind: "lead_lag", label: "lead–lag × PD" },
];
const LAW_CONTROLS = [
  { key: "controller.ki_a_per_rad_s", label: "ki, integral gain", unit: "A/(rad·s)", lin: [0, 0.03], step: 0.0001, family: "pid", start: 0.005 },
  { key: "controller.derivative_filter_s", label: "T_f, derivative filter (0: none)", unit: "s", lin: [0, 0.05], step: 0.0005, family: "pid", start: 0, absent: 0 },
  { key: "controller.tracking_time_s", label: "T_t, anti-windup tracking time", unit: "s", log: [0.001, 10], family: "pid", windup: "back_calculation", start: 0.1 },
  { key: "controller.lead_gain", label: "k_c, lead–lag gain", unit: "", log: [0.1, 10], family: "lead_lag", start: 1.2 },
  { key: "controller.lead_zero_s", label: "T_z, zero time constant", unit: "s", log: [0.001, 10], family: "lead_lag", start: 0.8 },
  { key: "controller.lead_pole_s", label: "T_p, pole time constant", unit: "s", log: [0.001, 10], family: "lead_lag", start: 0.1 },
  { key: "controller.current_limit_a", label: "I_max, current limit", unit: "A", log: [0.01, 2], limit: true, start: 0.1 },
];
for (const c of LAW_CONTROLS) c.fallback = c.start;
// The link's load (model.md §13, docs/loads.md): 0 means what leaving the
// key out means, so a key the preset lacks is sent only when it is not 0.
const LOAD_CONTROLS = [
  { key: "load.gravity_moment_n_m", label: "m·g·l_c, gravity moment (horizontal arm at θ = 0)", unit: "N·m", lin: [0, 1], step: 0.005, fallback: 0 },
  { key: "load.coulomb_friction_n_m", label: "F_c, Coulomb friction", unit: "N·m", lin: [0, 0.1], step: 0.0005, fallback: 0 },
  { key: "load.stiction_n_m", label: "F_s, stiction (≥ F_c; 0: F_c)", unit: "N·m", lin: [0, 0.1], step: 0.0005, fallback: 0 },
];
const ANTI_WINDUP = ["none", "back_calculation", "clamping"];
// A family's keys the page does not show: left out (KEY=none) when the
// preset has them and the family changes.
const OTHER_LAW_KEYS = {
  pid: ["controller.setpoint_weight", "controller.derivative_filter_n"],
  lead_lag: [],
  transfer_function: ["controller.numerator", "controller.denominator", "controller.domain"],
};

// What a sampled preset leaves out to become the continuous loop (KEY=none).
const RIG_KEYS = [
  "controller.sample_period_s", "controller.delay_s", "controller.velocity",
  "controller.velocity_filter_hz", "encoder.counts_per_rev", "driver.bandwidth_hz",
];
const T_END_S = 100;
const SAMPLE_RATE_HZ = 100;
const CLASS_COLOURS = {
  converged: "#cfe9d3", limit_cycle: "#f6c08f", diverged: "#e98f8a",
  undetermined: "#d0d0d0", neutral: "#c8dcf0", failed: "#555555",
};
const SLIDER_STEPS = 1000;

const S = {
  presetId: null, // null: the server's start preset
  base: {},       // the preset's values by key
  baseSampled: false,
  baseKind: "pd",    // the preset's controller.kind
  baseWindup: "none",
  values: {},
  sampled: false,
  kind: "pd",        // the picked family
  windup: "none",    // the picked anti-windup
  limited: false,    // whether the current limit is on
  inflight: null,
  mapAbort: null,
  mapTimer: null,
  mapSettingsKey: "",
  map: null,      // {gen, header, x, y, cells, done, end}
  mapGen: 0,      // maps asked for so far
  bound: null,
  timings: [],    // slider move -> figures redrawn, ms
  renders: 0,
};
window.mrlc = S;

const $ = (id) => document.getElementById(id);

function fmt(v, unit, digits = 4) {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  if (!Number.isFinite(v)) return (v > 0 ? "∞" : "−∞") + (unit ? " " + unit : "");
  const text = Math.abs(v) >= 1e-3 && Math.abs(v) < 1e5 || v === 0
    ? String(Number(v.toPrecision(digits))) : v.toExponential(digits - 1);
  return unit ? `${text} ${unit}` : text;
}

function setStatus(text, error = false) {
  const el = $("status");
  el.textContent = text;
  el.className = error ? "error" : "";
}

// ---- controls ---------------------------------------------------------

function range(c) {
  const v = S.base[c.key] ?? c.fallback;
  if (c.lin) return { lin: true, min: c.lin[0], max: Math.max(c.lin[1], 2 * (v || 0)) };
  if (c.log) return { lin: false, min: Math.min(c.log[0], v || c.log[0]), max: Math.max(c.log[1], v || 0) };
  return { lin: false, min: v / c.span, max: v * c.span };
}

function toSlider(c, v) {
  const r = range(c);
  const f = r.lin ? (v - r.min) / (r.max - r.min) : Math.log(v / r.min) / Math.log(r.max / r.min);
  return Math.round(Math.min(1, Math.max(0, f)) * SLIDER_STEPS);
}

function fromSlider(c, pos) {
  const r = range(c), f = pos / SLIDER_STEPS;
  const v = r.lin ? r.min + f * (r.max - r.min) : r.min * Math.pow(r.max / r.min, f);
  return Number(v.toPrecision(4));
}

function buildControls() {
  const box = $("controls");
  box.innerHTML = "<h2>Loop</h2>";
  for (const c of CONTROLS) {
    if (c.key === "controller.sample_period_s") box.appendChild(sampledToggle());
    box.appendChild(sliderControl(c));
  }
  box.appendChild(controllerControls());
  box.appendChild(loadControls());
  box.appendChild(referenceControls());
  const note = document.createElement("p");
  note.className = "note";
  note.id = "controls-note";
  box.appendChild(note);
}

function sliderControl(c) {
  const div = document.createElement("div");
  div.className = "control";
  div.id = "control-" + c.key;
  div.innerHTML = `<label for="slider-${c.key}"><span>${c.label}</span>` +
    `<span class="value" id="value-${c.key}"></span></label>` +
    `<input type="range" id="slider-${c.key}" name="${c.key}" min="0" max="${SLIDER_STEPS}" step="1">` +
    `<input type="number" id="number-${c.key}" aria-label="${c.label} in ${c.unit || "1"}" step="any"> ${c.unit}`;
  const slider = div.querySelector("input[type=range]");
  const number = div.querySelector("input[type=number]");
  slider.addEventListener("input", () => setValue(c, fromSlider(c, +slider.value)));
  number.addEventListener("change", () => {
    const v = Number(number.value);
    if (Number.isFinite(v)) setValue(c, v);
  });
  return div;
}

// The family select, its keys, the PID's anti-windup and the current limit.
function controllerControls() {
  const box = document.createElement("div");
  box.id = "controller";
  box.innerHTML = `<h2>Controller</h2><div class="control"><label for="controller-kind"><span>law</span>` +
    `<select id="controller-kind">${FAMILIES.map((f) => `<option value="${f.kind}">${f.label}</option>`).join("")}` +
    `</select></label></div>`;
  box.querySelector("#controller-kind").addEventListener("change", (e) => {
    S.kind = e.target.value;
    syncControls();
    update(true);
  });
  for (const c of LAW_CONTROLS) {
    if (c.limit) {
      const toggle = document.createElement("div");
      toggle.className = "control";
      toggle.innerHTML = `<label><span><input type="checkbox" id="current-limit"> limit the current (the driver's I_max)</span></label>`;
      toggle.querySelector("input").addEventListener("change", (e) => {
        S.limited = e.target.checked;
        syncControls();
        update(true);
      });
      box.appendChild(toggle);
    }
    if (c.windup) {
      const div = document.createElement("div");
      div.className = "control";
      div.id = "control-anti-windup";
      div.dataset.family = "pid";
      div.innerHTML = `<label for="anti-windup"><span>anti-windup</span><select id="anti-windup">` +
        ANTI_WINDUP.map((w) => `<option value="${w}">${w.replace("_", "-")}</option>`).join("") + `</select></label>`;
      div.querySelector("select").addEventListener("change", (e) => {
        S.windup = e.target.value;
        syncControls();
        update(true);
      });
      box.appendChild(div);
    }
    const div = sliderControl(c);
    if (c.family) div.dataset.family = c.family;
    box.appendChild(div);
  }
  return box;
}

function loadControls() {
  const box = document.createElement("div");
  box.id = "load";
  box.innerHTML = "<h2>Load</h2>";
  for (const c of LOAD_CONTROLS) box.appendChild(sliderControl(c));
  return box;
}

// The load's settings: a value that differs from the preset's, or a key
// the preset lacks set to more than 0; stiction needs a Coulomb friction,
// so a stiction alone sends F_c = 0 with it.
function loadQuery(q) {
  const sent = new Set();
  for (const c of LOAD_CONTROLS) {
    const v = S.values[c.key];
    if (c.key in S.base ? S.base[c.key] === v : !(v > 0)) continue;
    q.append("set", `${c.key}=${v}`);
    sent.add(c.key);
  }
  const coulomb = "load.coulomb_friction_n_m";
  if (sent.has("load.stiction_n_m") && !sent.has(coulomb) && !(coulomb in S.base)) q.append("set", `${coulomb}=0`);
}

function sampledToggle() {
  const div = document.createElement("div");
  div.className = "control";
  div.innerHTML = `<h2>Sampled controller</h2><label><span><input type="checkbox" id="sampled"> ` +
    `sample the control law (zero-order hold, delay)</span></label>`;
  div.querySelector("input").addEventListener("change", (e) => {
    S.sampled = e.target.checked;
    syncControls();
    update(true);
  });
  return div;
}

function setValue(c, v) {
  S.values[c.key] = v;
  showValue(c);
  update(!isGain(c.key));
}

function isGain(key) { return key === "kp" || key === "kd"; }

function showValue(c) {
  const v = S.values[c.key];
  $("value-" + c.key).textContent = fmt(v, c.unit);
  $("slider-" + c.key).value = v === undefined ? 0 : toSlider(c, v);
  const number = $("number-" + c.key);
  if (document.activeElement !== number) number.value = v === undefined ? "" : Number(v.toPrecision(6));
}

function syncControls() {
  const notes = [];
  $("sampled").checked = S.sampled;
  if (S.baseSampled && !S.sampled) notes.push("The preset's rig (sample period, delay, velocity estimate, encoder, driver) is left out: the continuous loop.");
  for (const c of CONTROLS) {
    const missing = !c.sampled && !(c.key in S.base);
    const off = Boolean(missing || (c.sampled && !S.sampled));
    const div = $("control-" + c.key);
    div.classList.toggle("disabled", off);
    div.querySelectorAll("input").forEach((i) => { i.disabled = off; });
    if (missing) notes.push(`${c.key} is not one value in this preset (e.g. unequal circuits): held.`);
    showValue(c);
  }
  syncController(notes);
  for (const c of LOAD_CONTROLS) showValue(c);
  $("controls-note").textContent = notes.join(" ");
}

// Shows the picked family's keys only; the tracking time with
// back-calculation only; the limit's value while the limit is on.
function syncController(notes) {
  const kind = $("controller-kind");
  if (!FAMILIES.some((f) => f.kind === S.kind)) {
    // A preset's law the picker does not offer (a transfer function): held.
    if (![...kind.options].some((o) => o.value === S.kind)) kind.add(new Option(S.kind.replace("_", " ") + " (the preset's)", S.kind));
    notes.push(`The preset's ${S.kind.replace("_", " ")} is held; its coefficients are the TOML's.`);
  }
  kind.value = S.kind;
  $("anti-windup").value = S.windup;
  $("current-limit").checked = S.limited;
  $("control-anti-windup").hidden = S.kind !== "pid";
  for (const c of LAW_CONTROLS) {
    const div = $("control-" + c.key);
    div.hidden = Boolean(c.family && c.family !== S.kind) || Boolean(c.windup && S.windup !== c.windup);
    const off = Boolean(c.limit && !S.limited);
    div.classList.toggle("disabled", off);
    div.querySelectorAll("input").forEach((i) => { i.disabled = off; });
    showValue(c);
  }
}

function applyPreset(answer) {
  S.presetId = answer.id;
  S.base = Object.fromEntries(answer.values.map((v) => [v.key, v.value]));
  S.baseSampled = answer.sampled;
  S.sampled = answer.sampled;
  S.values = {};
  for (const c of CONTROLS.concat(LAW_CONTROLS, LOAD_CONTROLS)) {
    const v = S.base[c.key] ?? c.fallback;
    if (v !== undefined) S.values[c.key] = v;
  }
  S.baseKind = S.kind = answer.controller_kind || "pd";
  S.baseWindup = S.windup = answer.anti_windup || "none";
  S.limited = "controller.current_limit_a" in S.base;
  $("preset-name").textContent = `preset ${answer.name}` +
    (answer.settings.length ? ` with ${answer.settings.join(", ")}` : "");
  syncControls();
}

// ---- queries ----------------------------------------------------------

// The model part of every query: the preset, the gains (unless the map
// sweeps them) and one set=KEY=VALUE per value that differs from the preset.
function modelQuery({ gains = true } = {}) {
  const q = new URLSearchParams();
  if (S.presetId) q.set("preset", S.presetId);
  if (gains) {
    q.set("kp", S.values.kp);
    q.set("kd", S.values.kd);
  }
  for (const c of CONTROLS) {
    if (isGain(c.key) || !(c.key in S.values)) continue;
    if (c.sampled && !S.sampled) continue;
    const v = S.values[c.key];
    if (c.key in S.base && S.base[c.key] === v) continue;
    if (!c.sampled && !(c.key in S.base)) continue;
    q.append("set", `${c.key}=${v}`);
  }
  if (S.baseSampled && !S.sampled) for (const key of RIG_KEYS) q.append("set", `${key}=none`);
  controllerQuery(q);
  loadQuery(q);
  return q;
}

// The controller's settings: none while the page's law is the preset's;
// otherwise the family, the values of its keys that differ from the
// preset's, and KEY=none for the preset's keys the law no longer has (the
// server refuses a PID's ki on a PD, naming the key).
function controllerQuery(q) {
  const kindChanged = S.kind !== S.baseKind;
  if (kindChanged) q.append("set", `controller.kind=${S.kind}`);
  if (kindChanged && OTHER_LAW_KEYS[S.baseKind]) {
    for (const key of OTHER_LAW_KEYS[S.baseKind]) q.append("set", `${key}=none`);
  }
  const windup = S.kind === "pid" ? S.windup : "none";
  if (windup !== (S.baseKind === "pid" ? S.baseWindup : "none")) {
    q.append("set", `controller.anti_windup=${windup}`);
  }
  for (const c of LAW_CONTROLS) {
    const inBase = c.key in S.base;
    const wanted = c.limit ? S.limited : c.family === S.kind && (!c.windup || windup === c.windup);
    if (!wanted) {
      if (inBase) q.append("set", `${c.key}=none`);
      continue;
    }
    const v = S.values[c.key];
    if (inBase ? S.base[c.key] === v : v === c.absent) continue;
    q.append("set", `${c.key}=${v}`);
  }
}

async function getJSON(url, signal) {
  const res = await fetch(url, { signal });
  const body = await res.json().catch(() => ({ message: `HTTP ${res.status}` }));
  if (!res.ok) {
    const e = new Error(body.message || `HTTP ${res.status}`);
    e.status = res.status;
    e.body = body;
    throw e;
  }
  return body;
}

// ---- the run, prediction and bounds -------------------------------------

let scheduled = null;

// Coalesces the input events of one frame into one update; a newer update
// aborts the requests of an older one.
function update(settingsChanged) {
  if (settingsChanged) scheduleMap();
  if (!scheduled) {
    scheduled = { t0: performance.now() };
    requestAnimationFrame(() => {
      const t0 = scheduled.t0;
      scheduled = null;
      refresh(t0);
    });
  }
}

async function refresh(t0) {
  if (S.inflight) S.inflight.abort();
  const ctl = new AbortController();
  S.inflight = ctl;
  const q = modelQuery();
  const run = new URLSearchParams(q);
  run.set("t_end", T_END_S);
  run.set("sample_rate", SAMPLE_RATE_HZ);
  referenceQuery(run);
  $("download-csv").href = "/api/trajectory?format=csv&" + run;
  $("download-toml").href = "/api/preset?format=toml&" + q;
  try {
    const [traj, pred, bound, nyq] = await Promise.all([
      // A refused run (a reference's bad value) is shown as refused, the rest still drawn.
      getJSON("/api/trajectory?" + run, ctl.signal).catch((e) => (e.name === "AbortError" ? Promise.reject(e) : { error: e })),
      getJSON("/api/predict?" + q, ctl.signal),
      bounds(q, ctl.signal),
      getJSON("/api/nyquist?" + q, ctl.signal).catch((e) => ({ error: e })),
    ]);
    if (ctl.signal.aborted) return;
    if (traj.error) clearRun(traj.error); else drawRun(traj);
    showPrediction(pred);
    showBounds(bound);
    showNyquist(nyq);
    drawMap();
    setStatus(traj.error ? traj.error.message : "", Boolean(traj.error));
    requestAnimationFrame(() => {
      S.timings.push(performance.now() - t0);
      S.renders += 1;
      document.body.dataset.renders = S.renders;
      document.body.dataset.lastRenderMs = S.timings[S.timings.length - 1].toFixed(1);
    });
  } catch (e) {
    if (e.name === "AbortError") return;
    setStatus(e.message, true);
  }
}

function showRun(summary) {
  const cls = $("class");
  cls.textContent = summary.class;
  cls.className = summary.class;
  cls.dataset.class = summary.class;
  $("decided-by").textContent = summary.decided_by;
  $("amplitude").textContent = fmt(summary.amplitude_rad, "rad");
  $("amplitude").dataset.value = summary.amplitude_rad ?? "";
  $("frequency").textContent = fmt(summary.frequency_hz, "Hz");
  $("period").textContent = fmt(summary.period_s, "s");
  $("growth").textContent = fmt(summary.growth_per_period, "");
  $("t-end-label").textContent = `${summary.end_s} s from θ = ${summary.initial_state.position_rad} rad`;
}

function showPrediction(p) {
  const c = p.corrected;
  $("hurwitz").textContent = p.hurwitz_stable ? "Hurwitz stable" : "unstable";
  $("pred-cycle").textContent = c.limit_cycle ? "yes" : "no";
  $("pred-frequency").textContent = fmt(c.frequency_hz, "Hz");
  $("pred-amplitude").textContent = fmt(c.amplitude_rad, "rad");
  $("pred-stable").textContent = c.stable === null ? "—" : c.stable ? "yes" : "no";
  $("pred-validity").textContent = !c.limit_cycle ? "—" :
    c.validity.length ? "outside: " + c.validity.join(", ") : "within the assumptions";
}

// The bound report at the operating point (both gains: kd_min at kp,
// kp_max at kd, `operating_point` with the margins and sides), exact only.
// Where it has no answer (kp = 0: no margins) the two one-gain reports
// stand in, and `error` says why the margins are missing.
async function bounds(q, signal) {
  const at = (drop) => {
    const b = new URLSearchParams(q);
    if (drop) b.delete(drop);
    b.set("simulated", "false");
    return getJSON("/api/bound?" + b, signal);
  };
  try {
    const report = await at(null);
    return { kdMin: report, kpMax: report, report };
  } catch (e) {
    if (e.name === "AbortError") throw e;
    const [kdMin, kpMax] = await Promise.all([
      at("kd").catch((e) => ({ error: e })),
      at("kp").catch((e) => ({ error: e })),
    ]);
    return { kdMin, kpMax, error: e };
  }
}

const pct = (m) => (m >= 0 ? "+" : "−") + Number(Math.abs(100 * m).toPrecision(2)) + " %";

function showBounds(b) {
  const kdMin = b.kdMin.kd_min, kpMax = b.kpMax.kp_max;
  const op = b.report?.operating_point;
  S.bound = { kdMin: kdMin?.exact_fluid_damping };
  $("boundary-kind").textContent = (b.kdMin.exact_boundary || b.kpMax.exact_boundary || "—").replace("_", " ");
  $("kd-min").textContent = kdMin ? fmt(kdMin.exact_fluid_damping, "A·s/rad") : (b.kdMin.error?.message ?? "—");
  $("kp-max").textContent = kpMax ? fmt(kpMax.exact_fluid_damping, "A/rad") : (b.kpMax.error?.message ?? "—");
  $("kd-min-eq29").textContent = kdMin ? fmt(kdMin.paper_eq29, "A·s/rad") : "—";
  // A PID's integral gain at the edge of stability at these kp, kd.
  const kiMax = op?.ki_max_a_per_rad_s;
  $("ki-max-row").hidden = kiMax === undefined || kiMax === null;
  $("ki-max").textContent = fmt(kiMax, "A/(rad·s)");
  $("ki-max").dataset.value = kiMax ?? "";
  let side = "—";
  if (op) {
    // The exact (fluid damping) boundaries, with how far inside each the point is.
    const rows = op.sides.filter((s) => s.method === "exact_fluid_damping" || s.method === "exact");
    side = (op.cycle_free ? "cycle-free side" : "limit-cycle side") + ": " + rows.map((s) =>
      `${s.boundary} ${s.relative_margin === null ? "(0)" : pct(s.relative_margin)}`).join(", ");
  } else if (kdMin) {
    side = S.values.kd >= kdMin.exact_fluid_damping ? "cycle-free side (kd ≥ kd_min)" : "limit-cycle side (kd < kd_min)";
  }
  $("side").textContent = side;
  showMargins(op?.margins, b.error);
}

// The margins of the linearised loop at the operating point: the library's
// record (`operating_point.margins`), null where there is no such margin.
const MARGINS = [
  ["stable", "linearised loop", (m) => `${m.stable ? "stable" : "unstable"} (${m.loop_kind})`],
  ["gain_margin", "gain margin (kp and kd together)", (m) => m.gain_margin_factor === null ? "∞ (no factor reaches the boundary)"
    : `× ${fmt(m.gain_margin_factor, "")} (${fmt(m.gain_margin_db, "dB", 3)})`],
  ["phase_margin_deg", "phase margin", (m) => fmt(m.phase_margin_deg, "°", 3)],
  ["delay_margin_s", "delay margin", (m) => m.delay_margin_s === null ? (m.stable ? "— (no gain crossover)" : "— (unstable)")
    : fmt(m.delay_margin_s, "s", 3)],
  ["damping_ratio", "damping ratio ζ (dominant pole)", (m) => fmt(m.dominant_pole.damping_ratio, "", 3)],
  ["crossovers", "gain / phase crossover", (m) => `${fmt(m.gain_crossover_hz, "Hz", 3)} / ${fmt(m.phase_crossover_hz, "Hz", 3)}`],
  ["bandwidth_hz", "closed-loop bandwidth", (m) => fmt(m.bandwidth_hz, "Hz", 3)],
];

function showMargins(m, error) {
  const body = $("margins");
  if (!m) {
    body.innerHTML = `<tr><th>margins</th><td class="note" id="margins-none"></td></tr>`;
    $("margins-none").textContent = error ? error.message : "—";
    return;
  }
  body.innerHTML = MARGINS.map(([key, label, text]) =>
    `<tr><th>${label}</th><td id="margin-${key}">${text(m)}</td></tr>`).join("");
  body.dataset.phaseMarginDeg = m.phase_margin_deg ?? "";
}

// ---- figures ----------------------------------------------------------

const plots = {};

function plotWidth(el) { return Math.max(260, el.clientWidth || 400); }

function timePlot(id, series, scales, axes, hooks = {}) {
  const el = $(id);
  return new uPlot({
    hooks,
    width: plotWidth(el), height: 230,
    scales: Object.assign({ x: { time: false } }, scales),
    series: [{ label: "t (s)" }, ...series],
    axes: [{ label: "t (s)" }, ...axes],
    legend: { live: false },
    cursor: { drag: { x: true, y: false } },
  }, [[0, 1], ...series.map(() => [null, null])], el);
}

// An (x, y) figure: uPlot's axes, grid and scales, the curves drawn by the
// draw hook through all points in order (a phase portrait's x is not monotonic).
function xyPlot(id, xLabel, yLabel, hooks = {}) {
  const el = $(id);
  const p = { curves: [], xr: [0, 1], yr: [0, 1] };
  p.u = new uPlot({
    width: plotWidth(el), height: id === "fig-map" ? 340 : 230,
    scales: { x: { time: false, range: () => p.xr }, y: { range: () => p.yr } },
    series: [{}, { show: false }],
    axes: [{ label: xLabel }, { label: yLabel }],
    legend: { show: false },
    cursor: { drag: { x: false, y: false }, points: { show: false } },
    hooks: {
      drawClear: [(u) => hooks.background && hooks.background(u)],
      draw: [(u) => { drawCurves(u, p.curves); if (hooks.foreground) hooks.foreground(u); }],
    },
  }, [[0, 1], [null, null]], el);
  return p;
}

function clip(u, ctx) {
  ctx.save();
  ctx.beginPath();
  ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
  ctx.clip();
}

function drawCurves(u, curves) {
  const ctx = u.ctx;
  clip(u, ctx);
  for (const c of curves) {
    ctx.beginPath();
    ctx.strokeStyle = c.colour;
    ctx.lineWidth = (c.width || 1.25) * uPlot.pxRatio;
    ctx.setLineDash((c.dash || []).map((d) => d * uPlot.pxRatio));
    let pen = false;
    for (let i = 0; i < c.x.length; i++) {
      if (c.y[i] === null || c.x[i] === null) { pen = false; continue; }
      const x = u.valToPos(c.x[i], "x", true), y = u.valToPos(c.y[i], "y", true);
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    }
    ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.restore();
}

function extent(arrays, pad = 0.05) {
  let lo = Infinity, hi = -Infinity;
  for (const a of arrays) for (const v of a) if (v !== null && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [-1, 1];
  if (hi - lo < 1e-12) { lo -= 1; hi += 1; }
  const d = (hi - lo) * pad;
  return [lo - d, hi + d];
}

function buildPlots() {
  timeResponsePlot(false);
  plots.current = timePlot("fig-current", [
    { label: "current i (A)", stroke: "#1f5fa8", scale: "A" },
    { label: "clutch 1 torque (N·m)", stroke: "#c2410c", scale: "Nm" },
    { label: "clutch 2 torque (N·m)", stroke: "#15803d", scale: "Nm" },
    { label: "command before the limit (A)", stroke: "#7c3aed", scale: "A", dash: [5, 4], show: false },
  ], { A: {}, Nm: {} }, [{ label: "i (A)", scale: "A" }, { label: "torque (N·m)", scale: "Nm", side: 1, grid: { show: false } }]);
  plots.phase = xyPlot("fig-phase", "θ (rad)", "θ̇ (rad/s)");
  plots.map = xyPlot("fig-map", "kp (A/rad)", "kd (A·s/rad)", { background: drawCells, foreground: drawOperatingPoint });
  plots.map.u.over.addEventListener("click", onMapClick);
  plots.map.u.over.style.cursor = "crosshair";
  window.addEventListener("resize", () => {
    for (const p of Object.values(plots)) {
      const u = p.u || p;
      u.setSize({ width: plotWidth(u.root.parentElement), height: u.height });
    }
  });
}

function drawRun(answer) {
  showRun(answer.summary);
  const c = answer.trajectory;
  drawTimeResponse(answer);
  const unsaturated = c.unsaturated_current_a;
  plots.current.setData([c.time_s, c.current_a, c.torque1_n_m, c.torque2_n_m,
    unsaturated || c.time_s.map(() => null)]);
  if (plots.current.series[4].show !== Boolean(unsaturated)) plots.current.setSeries(4, { show: Boolean(unsaturated) });
  drawControllerStates(c);
  const p = plots.phase;
  p.curves = [{ x: c.position_rad, y: c.velocity_rad_s, colour: "#1f5fa8", width: 1 }];
  p.xr = extent([c.position_rad]);
  p.yr = extent([c.velocity_rad_s]);
  p.u.setData([p.xr, [null, null]]);
  document.body.dataset.samples = c.time_s.length;
}

// The trajectory's controller states: the columns beyond the nine every
// run has and the command before the limit (`integral_rad_s`,
// `filtered_velocity_rad_s`, `lead_state_a`, …), each on its own scale;
// the figure is hidden for a law without states (the PD).
const BASE_COLUMNS = ["time_s", "position_rad", "velocity_rad_s", "field1_a_m", "field2_a_m",
  "current_a", "commanded_current_a", "torque1_n_m", "torque2_n_m", "unsaturated_current_a",
  "reference_rad", "tracking_error_rad"];
// [axis label, legend label] of a state (others go by their column name).
const STATE_LABELS = {
  integral_rad_s: ["∫e dt (rad·s)", "z = ∫(θ_ref − θ) dt, the integrator (rad·s)"],
  filtered_velocity_rad_s: ["v_f (rad/s)", "v_f, the filtered velocity (rad/s)"],
  lead_state_a: ["x_c (A)", "x_c, the lead–lag network's state (A)"],
};
const STATE_COLOURS = ["#b45309", "#0f766e", "#7c3aed", "#be185d"];

function drawControllerStates(c) {
  const names = Object.keys(c).filter((k) => !BASE_COLUMNS.includes(k));
  const figure = $("controller-figure");
  figure.hidden = names.length === 0;
  figure.dataset.states = names.join(",");
  if (!names.length) return;
  const key = names.join(",");
  if (!plots.controller || plots.controller.key !== key) {
    if (plots.controller) plots.controller.u.destroy();
    const scales = {}, axes = [];
    const series = names.map((n, i) => {
      scales[n] = {};
      const [axis, legend] = STATE_LABELS[n] || [n, n];
      if (i < 2) axes.push({ label: axis, scale: n, side: i ? 1 : 3, grid: { show: i === 0 }, stroke: STATE_COLOURS[i] });
      return { label: legend, stroke: STATE_COLOURS[i % STATE_COLOURS.length], scale: n };
    });
    plots.controller = { key, u: timePlot("fig-controller", series, scales, axes) };
  }
  plots.controller.u.setData([c.time_s, ...names.map((n) => c[n])]);
}

// ---- Nyquist ----------------------------------------------------------

// The library's NyquistDiagram (`describe --out`'s nyquist.json): the loop
// seen by the roll-off H(jω) (`loop_points`), the −1/N(A) locus (`locus`,
// on the negative real axis) and their intersections, the predicted
// cycles, in rad/(N·m·s).
function showNyquist(d) {
  const el = $("fig-nyquist"), legend = $("nyquist-legend");
  if (d.error) {
    if (plots.nyquist) { plots.nyquist.u.destroy(); delete plots.nyquist; }
    el.innerHTML = `<div class="message"></div>`;
    el.querySelector(".message").textContent = d.error.message;
    legend.textContent = "";
    return;
  }
  if (!plots.nyquist) {
    el.innerHTML = "";
    plots.nyquist = xyPlot("fig-nyquist", "Re H (rad/(N·m·s))", "Im H (rad/(N·m·s))", { foreground: drawIntersections });
  }
  drawNyquist(d);
  nyquistLegend(d);
}

function drawNyquist(d) {
  const p = plots.nyquist;
  const loop = { x: d.loop_points.map((v) => v.real_rad_per_n_m_s), y: d.loop_points.map((v) => v.imag_rad_per_n_m_s) };
  const locus = { x: d.locus.map((v) => v.real_rad_per_n_m_s), y: d.locus.map((v) => v.imag_rad_per_n_m_s) };
  p.curves = [
    { ...loop, colour: "#1f5fa8", width: 1.5 },
    { ...locus, colour: "#c2410c", width: 3 },
  ];
  p.intersections = d.intersections;
  // Frame the loop and where the locus starts; the locus runs on to −∞.
  const start = locus.x.length ? [Math.max(...locus.x)] : [];
  p.xr = extent([loop.x, start, d.intersections.map((i) => i.real_rad_per_n_m_s), [0]], 0.08);
  p.yr = extent([loop.y, [0]], 0.08);
  p.u.setData([p.xr, [null, null]]);
}

function nyquistLegend(d) {
  const items = [`<span style="color:#1f5fa8">━ H(jω), the loop seen by the roll-off (ω > 0)</span>`];
  if (d.locus.length) {
    const first = d.locus[0], last = d.locus[d.locus.length - 1];
    const leftwards = last.real_rad_per_n_m_s < first.real_rad_per_n_m_s;
    items.push(`<span style="color:#c2410c">━ −1/N(A), ${d.roll_off_model.replace(/_/g, " ")}, field of a cycle at ` +
      `${fmt(d.locus_frequency_hz, "Hz", 3)}; A grows ${leftwards ? "leftwards" : "rightwards"}</span>`);
  } else {
    items.push("<span>no −1/N(A) locus: H(jω) does not cross the negative real axis</span>");
  }
  if (!d.intersections.length) items.push(`<span id="nyquist-none">no intersection: no limit cycle predicted</span>`);
  d.intersections.forEach((i, k) => items.push(`<span class="intersection" id="nyquist-cycle-${k}">${i.stable ? "●" : "○"} ` +
    `${intersectionText(i)} (velocity ${fmt(i.velocity_amplitude_rad_s, "rad/s", 3)})</span>`));
  $("nyquist-legend").innerHTML = items.join("");
  $("fig-nyquist").dataset.intersections = d.intersections.length;
}

function intersectionText(i) {
  return `A = ${fmt(i.position_amplitude_rad, "rad", 3)}, f = ${fmt(i.frequency_hz, "Hz", 3)}, ${i.stable ? "stable" : "unstable"}`;
}

function drawIntersections(u) {
  const p = plots.nyquist;
  if (!p || !p.intersections) return;
  const ctx = u.ctx;
  clip(u, ctx);
  ctx.font = `${11 * uPlot.pxRatio}px system-ui, sans-serif`;
  ctx.textAlign = "left"; // uPlot leaves its axes' alignment set
  ctx.textBaseline = "alphabetic";
  p.intersections.forEach((i, k) => {
    const x = u.valToPos(i.real_rad_per_n_m_s, "x", true), y = u.valToPos(0, "y", true);
    ctx.beginPath();
    ctx.arc(x, y, 5 * uPlot.pxRatio, 0, 2 * Math.PI);
    ctx.fillStyle = i.stable ? "#111" : "#fff";
    ctx.strokeStyle = "#111";
    ctx.lineWidth = 1.5 * uPlot.pxRatio;
    ctx.fill();
    ctx.stroke();
    const text = intersectionText(i);
    // Keep the label inside the plot: right of the point unless that overflows.
    const w = ctx.measureText(text).width, gap = 8 * uPlot.pxRatio, h = 14 * uPlot.pxRatio;
    const tx = x + gap + w > u.bbox.left + u.bbox.width ? x - gap - w : x + gap;
    const ty = y - gap - k * h;
    ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
    ctx.fillRect(tx - 2, ty - 0.8 * h, w + 4, h);
    ctx.fillStyle = "#111";
    ctx.fillText(text, tx, ty);
  });
  ctx.restore();
}

// ---- the map ------------------------------------------------------------

function nice(v) {
  const e = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of [1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10]) if (m * e >= v) return m * e;
  return 10 * e;
}

function mapAxes() {
  const kdMin = S.bound?.kdMin ?? 0.025;
  return {
    kp: nice(Math.max(1.2, 1.5 * S.values.kp)),
    kd: nice(Math.max(0.05, 1.5 * S.values.kd, 2 * kdMin)),
  };
}

function scheduleMap() {
  clearTimeout(S.mapTimer);
  S.mapTimer = setTimeout(refreshMap, 350);
}

function parseAxis(spec) {
  const [, range] = spec.split("=");
  const [start, stop, count] = range.split(":").map(Number);
  return { start, stop, count, step: count > 1 ? (stop - start) / (count - 1) : 1 };
}

async function refreshMap() {
  if (S.mapAbort) S.mapAbort.abort();
  const ctl = new AbortController();
  S.mapAbort = ctl;
  S.mapGen += 1;
  const ax = mapAxes();
  const q = modelQuery({ gains: false });
  q.set("x", `kp=0:${ax.kp}:25`);
  q.set("y", `kd=0:${ax.kd}:21`);
  S.mapSettingsKey = q.toString();
  const legend = $("map-legend");
  try {
    const res = await fetch("/api/map?" + q, { signal: ctl.signal });
    if (!res.ok) throw new Error((await res.json()).message);
    const reader = res.body.getReader();
    const decoder = new TextDecoder();
    let buffer = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buffer += decoder.decode(value, { stream: true });
      let i;
      while ((i = buffer.indexOf("\n")) >= 0) {
        mapRecord(JSON.parse(buffer.slice(0, i)));
        buffer = buffer.slice(i + 1);
      }
      mapLegend();
      drawMap();
    }
  } catch (e) {
    if (e.name !== "AbortError") legend.textContent = "map: " + e.message;
  }
}

function mapRecord(r) {
  if ("x_axis" in r) {
    const x = parseAxis(r.x_axis), y = parseAxis(r.y_axis);
    S.map = { gen: S.mapGen, header: r, x, y, cells: new Array(r.points).fill(null), done: 0, end: null };
    const p = plots.map;
    p.xr = [x.start - x.step / 2, x.stop + x.step / 2];
    p.yr = [y.start - y.step / 2, y.stop + y.step / 2];
    const kp = r.boundary.map((b) => b.kp_a_per_rad);
    p.curves = [
      { x: kp, y: r.boundary.map((b) => b.kd_min_a_s_per_rad), colour: "#111", width: 2 },
      { x: kp, y: r.boundary.map((b) => b.kd_max_a_s_per_rad), colour: "#111", width: 2, dash: [6, 4] },
    ];
    p.u.setData([p.xr, [null, null]]);
  } else if ("index" in r && S.map) {
    S.map.cells[r.index] = r.class;
    S.map.done += 1;
  } else if ("complete" in r && S.map) {
    S.map.end = r;
  }
}

function mapLegend() {
  const m = S.map;
  if (!m) return;
  const seen = [...new Set(m.cells.filter(Boolean))];
  const items = seen.map((c) => `<span><span class="swatch" style="background:${CLASS_COLOURS[c]}"></span>${c.replace("_", " ")}</span>`);
  items.push(`<span>━ exact boundary kd_min (${m.header.exact_boundary.replace("_", " ")}, fluid damping)</span>`);
  if (m.header.boundary.some((b) => b.kd_max_a_s_per_rad !== null)) items.push("<span>╌ upper edge kd_max</span>");
  items.push("<span>● operating point</span>");
  const progress = m.end ? (m.end.complete ? `${m.done} points in ${m.end.elapsed_s.toFixed(1)} s` : m.end.reason)
    : `${m.done} / ${m.header.points} points`;
  items.push(`<span>cells: ${T_END_S}-s runs from θ = 0.5 rad; ${progress}</span>`);
  $("map-legend").innerHTML = items.join("");
  $("fig-map").dataset.points = m.done;
}

let mapDrawQueued = false;
function drawMap() {
  if (mapDrawQueued || !plots.map) return;
  mapDrawQueued = true;
  requestAnimationFrame(() => { mapDrawQueued = false; plots.map.u.redraw(false, false); });
}

function drawCells(u) {
  const m = S.map;
  if (!m) return;
  const ctx = u.ctx;
  clip(u, ctx);
  for (let i = 0; i < m.cells.length; i++) {
    const c = m.cells[i];
    if (!c) continue;
    const xi = i % m.x.count, yi = Math.floor(i / m.x.count);
    const x = m.x.start + xi * m.x.step, y = m.y.start + yi * m.y.step;
    const x0 = u.valToPos(x - m.x.step / 2, "x", true), x1 = u.valToPos(x + m.x.step / 2, "x", true);
    const y0 = u.valToPos(y - m.y.step / 2, "y", true), y1 = u.valToPos(y + m.y.step / 2, "y", true);
    ctx.fillStyle = CLASS_COLOURS[c] || "#fff";
    ctx.fillRect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0) + 0.5, Math.abs(y1 - y0) + 0.5);
  }
  ctx.restore();
}

function drawOperatingPoint(u) {
  const ctx = u.ctx;
  const x = u.valToPos(S.values.kp, "x", true), y = u.valToPos(S.values.kd, "y", true);
  ctx.save();
  ctx.beginPath();
  ctx.arc(x, y, 6 * uPlot.pxRatio, 0, 2 * Math.PI);
  ctx.fillStyle = "#1f5fa8";
  ctx.strokeStyle = "#fff";
  ctx.lineWidth = 2 * uPlot.pxRatio;
  ctx.fill();
  ctx.stroke();
  ctx.restore();
  // Leaving the map's range re-draws the map around the new point.
  const ax = mapAxes();
  if (S.map && (S.values.kp > S.map.x.stop || S.values.kd > S.map.y.stop) &&
      (ax.kp > S.map.x.stop || ax.kd > S.map.y.stop)) scheduleMap();
}

function onMapClick(e) {
  const u = plots.map.u;
  const kp = Math.max(0, Number(u.posToVal(e.offsetX, "x").toPrecision(3)));
  const kd = Math.max(0, Number(u.posToVal(e.offsetY, "y").toPrecision(3)));
  S.values.kp = kp;
  S.values.kd = kd;
  for (const c of CONTROLS.filter((c) => isGain(c.key))) showValue(c);
  update(false);
}

// ---- presets ------------------------------------------------------------

async function loadPresetFile(file) {
  try {
    const text = await file.text();
    const res = await fetch("/api/preset", { method: "POST", body: text, headers: { "content-type": "application/toml" } });
    const body = await res.json();
    if (!res.ok) throw new Error(body.message);
    applyPreset(body);
    setStatus(`loaded ${file.name}`);
    update(true);
  } catch (e) {
    setStatus(`${file.name}: ${e.message}`, true);
  }
}

async function start() {
  buildControls();
  buildPlots();
  $("load-toml").addEventListener("change", (e) => e.target.files[0] && loadPresetFile(e.target.files[0]));
  $("reset").addEventListener("click", async () => {
    const q = S.presetId ? "?preset=" + encodeURIComponent(S.presetId) : "";
    applyPreset(await getJSON("/api/preset" + q));
    update(true);
  });
  try {
    applyPreset(await getJSON("/api/preset"));
    update(true);
  } catch (e) {
    setStatus(e.message, true);
  }
}

start();
