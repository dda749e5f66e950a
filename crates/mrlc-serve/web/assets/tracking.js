// The reference picker and the tracking report (docs/references.md): a
// ramp or a sine sent as the run's `reference`, θ_ref and the tracking
// error drawn on the time response, the API's tracking report shown; and
// the sticks by friction the trajectory answers with, shaded there. A
// value the API refuses shows its error and clears the run's figures:
// never the previous run drawn as if it were this one.
"use strict";

// Each kind's fields, in the order of the API's text form
// (`ramp:RATE_RAD_S,T0_S,T1_S`, `sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ,PHASE_RAD`).
const REFERENCE_KINDS = {
  none: { label: "none (free response)", fields: [] },
  ramp: {
    label: "ramp, holding after its end",
    fields: [
      { id: "rate", label: "rate", unit: "rad/s", start: "0.01" },
      { id: "t0", label: "from", unit: "s", start: "10" },
      { id: "t1", label: "to", unit: "s", start: "60" },
    ],
  },
  sine: {
    label: "sine",
    fields: [
      { id: "offset", label: "offset", unit: "rad", start: "0" },
      { id: "amplitude", label: "amplitude", unit: "rad", start: "0.1" },
      { id: "frequency", label: "frequency", unit: "Hz", start: "0.3" },
      { id: "phase", label: "phase", unit: "rad", start: "0" },
    ],
  },
};

const TRACK = {
  kind: "none",
  stuck: [],       // [{start_s, end_s, …}] of the last run
  tracking: null,  // whether the time plot has the reference's series
};
window.mrlcTracking = TRACK;

function referenceControls() {
  const box = document.createElement("div");
  box.id = "reference";
  const options = Object.entries(REFERENCE_KINDS)
    .map(([kind, k]) => `<option value="${kind}">${k.label}</option>`).join("");
  box.innerHTML = `<h2>Reference</h2><div class="control"><label for="reference-kind"><span>θ_ref</span>` +
    `<select id="reference-kind">${options}</select></label></div>`;
  for (const [kind, k] of Object.entries(REFERENCE_KINDS)) {
    for (const f of k.fields) {
      const div = document.createElement("div");
      div.className = "control";
      div.dataset.reference = kind;
      div.hidden = true;
      const id = `reference-${kind}-${f.id}`;
      // Text, not a number box: what is typed (NaN, −1) goes to the API,
      // which names what it refuses.
      div.innerHTML = `<label for="${id}"><span>${f.label}</span><span>` +
        `<input type="text" inputmode="decimal" id="${id}" value="${f.start}"> ${f.unit}</span></label>`;
      div.querySelector("input").addEventListener("change", () => update(false));
      box.appendChild(div);
    }
  }
  box.querySelector("#reference-kind").addEventListener("change", (e) => {
    TRACK.kind = e.target.value;
    for (const div of box.querySelectorAll("[data-reference]")) div.hidden = div.dataset.reference !== TRACK.kind;
    update(false);
  });
  return box;
}

// The run's `reference`, as typed (none: the free response).
function referenceQuery(q) {
  const k = REFERENCE_KINDS[TRACK.kind];
  if (!k.fields.length) return;
  const values = k.fields.map((f) => $(`reference-${TRACK.kind}-${f.id}`).value.trim());
  q.set("reference", `${TRACK.kind}:${values.join(",")}`);
}

// The time response: θ, and with a reference θ_ref (dashed) and the
// error on its own axis; rebuilt when that changes.
function timeResponsePlot(tracking) {
  if (plots.time && TRACK.tracking === tracking) return plots.time;
  if (plots.time) plots.time.destroy();
  const series = [{ label: "θ (rad)", stroke: "#1f5fa8", width: 1.25 }];
  const axes = [{ label: "θ (rad)" }];
  const scales = {};
  if (tracking) {
    series.push({ label: "θ_ref (rad)", stroke: "#c2410c", width: 1.5, dash: [6, 4] });
    series.push({ label: "error θ_ref − θ (rad)", stroke: "#15803d", width: 1, scale: "e" });
    scales.e = {};
    axes.push({ label: "error (rad)", scale: "e", side: 1, grid: { show: false } });
  }
  plots.time = timePlot("fig-time", series, scales, axes, { drawClear: [shadeStuck] });
  TRACK.tracking = tracking;
  $("fig-time").dataset.tracking = tracking ? "yes" : "no";
  return plots.time;
}

// The sticks of the last run, shaded over the plot's height.
function shadeStuck(u) {
  if (!TRACK.stuck.length) return;
  const ctx = u.ctx;
  clip(u, ctx);
  ctx.fillStyle = "rgba(255, 170, 60, 0.35)";
  for (const s of TRACK.stuck) {
    const x0 = u.valToPos(s.start_s, "x", true), x1 = u.valToPos(s.end_s, "x", true);
    ctx.fillRect(x0, u.bbox.top, Math.max(x1 - x0, uPlot.pxRatio), u.bbox.height);
  }
  ctx.restore();
}

function drawTimeResponse(answer) {
  const c = answer.trajectory;
  TRACK.stuck = answer.stuck || [];
  const tracking = Boolean(c.reference_rad);
  const u = timeResponsePlot(tracking);
  u.setData(tracking ? [c.time_s, c.position_rad, c.reference_rad, c.tracking_error_rad] : [c.time_s, c.position_rad]);
  $("fig-time").dataset.stuck = TRACK.stuck.length;
  showStuck(answer.summary.stuck);
  showTracking(answer.summary.tracking);
}

function showStuck(s) {
  $("stuck-row").hidden = !s;
  $("stuck").textContent = s ? `${s.count} time(s), ${fmt(s.total_s, "s")} in all (shaded)` : "";
}

// The tracking report's numbers (absent for the free response).
function showTracking(t, refused) {
  const box = $("tracking-box");
  box.hidden = !t && !refused;
  if (box.hidden) return;
  const cls = $("tracking-class");
  cls.textContent = refused ? "refused" : t.class.replaceAll("_", " ");
  cls.dataset.class = refused ? "refused" : t.class;
  cls.className = refused ? "diverged" : t.class === "tracking" ? "converged" : "limit_cycle";
  $("tracking-reference").textContent = refused ? TRACK.kind : t.reference;
  const v = (key, unit) => (t && t[key] !== undefined ? fmt(t[key], unit) : "—");
  $("tracking-rms").textContent = v("rms_error_rad", "rad");
  $("tracking-rms").dataset.value = t ? t.rms_error_rad : "";
  $("tracking-peak").textContent = v("peak_error_rad", "rad");
  $("tracking-mean").textContent = v("mean_error_rad", "rad");
  $("tracking-cycle").textContent = t && t.cycle_frequency_hz !== undefined
    ? `${fmt(t.cycle_frequency_hz, "Hz")}, amplitude ${fmt(t.cycle_amplitude_rad, "rad")}` +
      (t.locked_periods ? `, locked ${t.locked_harmonic}/${t.locked_periods}` : "")
    : "none";
  $("tracking-reason").textContent = refused ? refused : t.reason;
}

// A run the API refused: its figures emptied, the error where the report goes.
function clearRun(error) {
  const u = timeResponsePlot(false);
  TRACK.stuck = [];
  u.setData([[], []]);
  plots.current.setData([[], [], [], [], []]);
  const p = plots.phase;
  p.curves = [];
  p.u.setData([p.xr, [null, null]]);
  for (const id of ["class", "decided-by", "amplitude", "frequency", "period", "growth"]) $(id).textContent = "—";
  $("class").dataset.class = "refused";
  document.body.dataset.samples = 0;
  showStuck(null);
  showTracking(null, TRACK.kind === "none" ? null : error.message);
}
