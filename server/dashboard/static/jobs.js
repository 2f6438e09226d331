// The job list: your jobs (an admin's: everyone's), refreshed every two seconds, with each
// impact's key parameters (h or V_p, D_p, from its spec) and, once it SUCCEEDED, its results
// (δ, D_c, t_c from summary.json), and why a job FAILED or was CANCELLED. A job's spec and
// summary do not change, so each is fetched once and kept.
"use strict";

const details = new Map();  // job id → {parameters, results} (promises while loading)

function progressCell(row, job) {
  const td = row.insertCell();
  if (job.state === "SUCCEEDED") {
    td.textContent = "done";
  } else if (job.state === "RUNNING" && job.fraction_done >= 0) {
    const bar = document.createElement("progress");
    bar.max = 1;
    bar.value = job.fraction_done;
    td.append(bar, ` ${job.phase} ${(100 * job.fraction_done).toFixed(0)} %`);
  } else {
    td.textContent = job.state === "RUNNING" ? job.phase || "starting" : "–";
  }
}

const mm = (metres) => `${(1000 * Number(metres)).toPrecision(3)} mm`;

// "h 50 mm · D_p 15 mm" (or "V_p 2.5 m/s" when the spec gives the speed).
function parametersText(specJson) {
  const p = (JSON.parse(specJson).projectile) || {};
  const fall = Number(p.impact_speed) > 0 ? `V_p ${Number(p.impact_speed).toPrecision(3)} m/s`
      : `h ${mm(p.drop_height === undefined ? 0.1 : p.drop_height)}`;
  return `${fall} · D_p ${mm(p.diameter === undefined ? 0.015 : p.diameter)}`;
}

function resultsText(s) {
  let text = `δ ${mm(s.penetration_depth_m)} · D_c ${mm(s.crater_diameter_m)} · ` +
      `t_c ${(1000 * Number(s.stopping_time_s)).toPrecision(3)} ms`;
  if ((s.warnings || []).length > 0) text += ` · ${s.warnings.length} warning(s)`;
  return text;
}

// Loads a job's parameters (and results once it SUCCEEDED) in the background; the next refresh
// shows them.
function load(job) {
  const known = details.get(job.id) || {};
  if (known.parameters === undefined && job.kind === "IMPACT") {
    known.parameters = null;
    crater.getJson(`/api/jobs/${job.id}`).then((full) => { known.parameters = parametersText(full.spec_json); })
      .catch(() => { known.parameters = ""; });
  }
  if (known.results === undefined && job.state === "SUCCEEDED" && job.kind === "IMPACT") {
    known.results = null;
    crater.getJson(`/api/jobs/${job.id}/files/summary.json`).then((s) => {
      known.results = resultsText(s);
      known.warnings = (s.warnings || []).join("; ");
    }).catch(() => { known.results = ""; });
  }
  details.set(job.id, known);
  return known;
}

function jobRow(tbody, job) {
  const known = load(job);
  const row = tbody.insertRow();
  row.dataset.jobId = job.id;
  crater.linkCell(row, `/jobs/${job.id}`, job.id);
  crater.cell(row, job.scene).title = job.scene;
  crater.cell(row, known.parameters || "", "parameters");
  crater.cell(row, job.owner);
  crater.cell(row, job.kind.toLowerCase());
  crater.cell(row, job.state, `state ${job.state.toLowerCase()}`).title = job.reason;
  crater.cell(row, job.grains.toLocaleString(), "number");
  progressCell(row, job);
  crater.cell(row, job.state === "RUNNING" ? crater.duration(job.eta_seconds) : "–", "number");
  // The results, or why the job ended without them.
  const note = job.state === "FAILED" || job.state === "CANCELLED" ? job.reason : known.results || "";
  const cell = crater.cell(row, note, job.reason && job.state !== "SUCCEEDED" ? "note error" : "note");
  if (known.warnings) cell.title = known.warnings;
  crater.cell(row, crater.time(job.create_time));
}

async function refresh() {
  try {
    const list = await crater.getJson("/api/jobs");
    document.getElementById("user").textContent = list.user + (list.admin ? " (admin)" : "");
    document.getElementById("scope").textContent = list.admin ? "everyone's" : "yours";
    const tbody = document.querySelector("#jobs tbody");
    tbody.replaceChildren();
    list.jobs.forEach((job) => jobRow(tbody, job));
    document.getElementById("empty").hidden = list.jobs.length > 0;
    crater.showError(null);
  } catch (error) {
    crater.showError(error);
  }
}

refresh();
setInterval(refresh, 2000);
