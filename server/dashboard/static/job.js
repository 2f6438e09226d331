// One job's page: its state and progress, the live kinematics charts and θ slices from the
// job's event stream (Server-Sent Events, id = seq: on a reconnect the browser sends
// Last-Event-ID and the server resumes right after it), and the result once it SUCCEEDED.
// What the page received is also written into data-* attributes of <body> (last seq, gaps,
// duplicates, kinematics points) so that a test can compare it with the gRPC API.
"use strict";

const jobId = location.pathname.split("/").pop();
const view = {lastSeq: 0, gaps: 0, duplicates: 0, connects: 0, points: 0, slices: [], following: true};
const charts = plots.kinematicsCharts();
let job = null;
let geometry = {diameter: 0.015, gravity: 9.81};
let source = null;

function text(id, value) {
  document.getElementById(id).textContent = value;
}

function showState(state, reason) {
  const badge = document.getElementById("job-state");
  badge.textContent = state;
  badge.className = `state ${state.toLowerCase()}`;
  document.body.dataset.state = state;
  const why = document.getElementById("job-reason");
  why.textContent = reason || "";
  why.hidden = !reason;
  const active = state === "QUEUED" || state === "RUNNING";
  document.getElementById("cancel").hidden = !(active && job && job.mine);
}

function showProgress(p) {
  if (view.ended) return;  // a finished job's page keeps its final state
  const fraction = crater.num(p.fraction_done);
  const bar = document.getElementById("progress");
  if (fraction >= 0) bar.value = fraction; else bar.removeAttribute("value");
  text("progress-text", `${p.phase || ""} step ${crater.num(p.step).toLocaleString()}` +
       (fraction >= 0 ? ` · ${(100 * fraction).toFixed(0)} %` : ""));
  text("eta", crater.duration(crater.num(p.eta_seconds)));
}

function showSlice(index) {
  const slice = view.slices[index];
  if (!slice) return;
  const range = heatmap.drawTheta(document.getElementById("theta"), slice);
  text("theta-label", `slice ${index + 1} of ${view.slices.length}, t = ${(1000 * crater.num(slice.time_s)).toFixed(2)} ms`);
  text("theta-scale", `square-root scale 0 … ${range.top.toExponential(1)} m²/s²`);
}

function addSlice(slice) {
  view.slices.push(slice);
  const slider = document.getElementById("theta-slider");
  slider.disabled = false;
  slider.max = String(view.slices.length - 1);
  if (view.following) {
    slider.value = slider.max;
    showSlice(view.slices.length - 1);
  }
  document.body.dataset.slices = String(view.slices.length);
}

function record(seq) {
  if (seq <= view.lastSeq) {
    view.duplicates += 1;
    return false;
  }
  if (seq !== view.lastSeq + 1) view.gaps += 1;
  view.lastSeq = seq;
  Object.assign(document.body.dataset, {lastSeq: seq, gaps: view.gaps, duplicates: view.duplicates});
  return true;
}

function onEvent(message) {
  const event = JSON.parse(message.data);
  if (!record(Number(message.lastEventId))) return;
  if (event.kinematics) {
    view.points += plots.appendKinematics(charts, event.kinematics, geometry.diameter, geometry.gravity);
    document.body.dataset.kinematicsPoints = String(view.points);
    plots.scheduleUpdate(charts);
  } else if (event.temperature) {
    addSlice(event.temperature);
  } else if (event.progress) {
    showProgress(event.progress);
  } else if (event.state) {
    showState(event.state.state, event.state.reason);
    if (["SUCCEEDED", "FAILED", "CANCELLED"].includes(event.state.state)) finish(event.state.state);
  }
}

function connect() {
  source = new EventSource(`/api/jobs/${jobId}/events?after=${view.lastSeq}`);
  source.onopen = () => {
    view.connects += 1;
    document.body.dataset.connects = String(view.connects);
    text("stream-info", `live (connection ${view.connects})`);
  };
  source.onmessage = onEvent;
  // The browser reconnects by itself (with Last-Event-ID); a closed source means the server
  // said there is nothing more (204) or refused the stream.
  source.onerror = () => {
    if (source.readyState === EventSource.CLOSED) text("stream-info", `closed after seq ${view.lastSeq}`);
    else text("stream-info", `reconnecting after seq ${view.lastSeq}`);
  };
}

const summaryRows = [
  ["penetration_depth_m", "δ, penetration depth", 1000, "mm"],
  ["crater_diameter_m", "D_c, crater diameter (rim to rim)", 1000, "mm"],
  ["crater_diameter_zero_m", "D_0, diameter at zero height change", 1000, "mm"],
  ["stopping_time_s", "t_c, stopping time", 1000, "ms"],
  ["peak_acceleration_g", "a_y,peak / g", 1, ""],
  ["rebound_m", "rebound", 1000, "mm"],
  ["impact_speed_m_s", "V_p, impact speed", 1, "m/s"],
  ["packing_fraction", "φ, packing fraction", 1, ""],
  ["grains", "grains", 0, ""],
  ["steps", "impact steps", 0, ""],
  ["wall_seconds", "impact wall time", 1, "s"],
  ["stop_reason", "stopped by", null, ""],
];

function showSummary(summary) {
  // The solver's warnings (soft grains, a physically empty result: δ ≤ 0 or no crater).
  const list = document.getElementById("warnings");
  list.replaceChildren(...(summary.warnings || []).map((w) => Object.assign(document.createElement("li"), {textContent: `warning: ${w}`})));
  list.hidden = list.childElementCount === 0;
  document.body.dataset.warnings = String(list.childElementCount);
  const tbody = document.querySelector("#summary tbody");
  tbody.replaceChildren();
  for (const [key, label, scale, unit] of summaryRows) {
    const row = tbody.insertRow();
    row.id = `summary-${key}`;
    crater.cell(row, label);
    const value = summary[key];
    // scale null: text; 0: a count; else a number shown in the unit.
    const shown = scale === null ? String(value)
        : scale === 0 ? Number(value).toLocaleString() : `${(Number(value) * scale).toPrecision(5)} ${unit}`;
    const cell = crater.cell(row, shown, "number");
    cell.dataset.value = String(value);  // the exact number, for comparison with the API
  }
}

async function showResult() {
  const base = `/api/jobs/${jobId}/files`;
  document.getElementById("download-h5").href = `${base}/result.h5`;
  document.getElementById("download-xmf").href = `${base}/result.xmf`;
  document.getElementById("download-summary").href = `${base}/summary.json`;
  showSummary(await crater.getJson(`${base}/summary.json`));
  const map = await crater.getJson(`${base}/crater.json`);
  const extent = heatmap.drawCrater(document.getElementById("crater-map"), map);
  text("crater-scale", `(blue −${(1000 * extent).toFixed(2)} mm … red +${(1000 * extent).toFixed(2)} mm)`);
  plots.profile(map.profile);
  document.getElementById("finished").hidden = false;
  document.body.dataset.result = "shown";
}

// The progress line of a job that ended: 100 % and "done" when it SUCCEEDED, else the state
// where it stopped (the bar keeps the fraction it reached).
function showEnded(state) {
  view.ended = true;
  const bar = document.getElementById("progress");
  text("eta", "–");
  if (state === "SUCCEEDED") {
    bar.value = 1;
    text("progress-text", "done · 100 %");
  } else {
    if (!bar.hasAttribute("value")) bar.value = 0;
    const at = document.getElementById("progress-text").textContent;
    text("progress-text", `${state.toLowerCase()}${at && at !== "waiting" ? ` at ${at}` : ""}`);
  }
  document.body.dataset.progress = String(bar.value);
}

async function finish(state) {
  if (source) source.close();
  text("stream-info", `complete: ${view.lastSeq} events`);
  plots.scheduleUpdate(charts);
  showEnded(state);
  if (state === "SUCCEEDED") {
    try {
      await showResult();
    } catch (error) {
      crater.showError(error);
    }
  }
}

function specGeometry(specJson) {
  const spec = JSON.parse(specJson);
  return {
    diameter: (spec.projectile && spec.projectile.diameter) || 0.015,
    gravity: (spec.numerics && spec.numerics.gravity) || 9.81,
  };
}

async function start() {
  try {
    job = await crater.getJson(`/api/jobs/${jobId}`);
    const me = await crater.getJson("/api/me");
    job.mine = me.user === job.owner || me.admin;
    geometry = specGeometry(job.spec_json);
    document.title = `crater · ${job.id}`;
    text("job-id", job.id);
    text("job-scene", job.scene);
    text("job-owner", job.owner);
    text("job-grains", job.grains.toLocaleString());
    showState(job.state, job.reason);
    if (job.state === "SUCCEEDED") showEnded(job.state);  // the replayed progress is history
    if (job.resumes > 0) {  // the daemon resumed it from a checkpoint (issue 28)
      text("job-resumed", `resumed ${job.resumes}× from a checkpoint, last from ${job.resumed_from}`);
      document.getElementById("job-resumed").hidden = false;
    }
    connect();
  } catch (error) {
    crater.showError(error);
  }
}

document.getElementById("theta-slider").addEventListener("input", (e) => {
  const index = Number(e.target.value);
  view.following = index === view.slices.length - 1;
  showSlice(index);
});

document.getElementById("cancel").addEventListener("click", async () => {
  try {
    const updated = await crater.post(`/api/jobs/${jobId}/cancel`);
    showState(updated.state, updated.reason);
  } catch (error) {
    crater.showError(error);
  }
});

start();
