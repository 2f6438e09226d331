// One study's page: its members' states, its table (GetStudyTable's, from /api/studies/ID/table:
// per point n and mean ± se of each observable) and a chart of the means with error bars. It
// polls the study every two seconds and fetches the table again whenever the study's event log
// has grown (a member changed state or finished), so the chart grows as members finish; it
// stops once the study has ended and its final table is shown. The exact numbers are kept in
// data-* attributes of the cells (and <body>) so that a test can compare them with the gRPC API.
"use strict";

const studyId = location.pathname.split("/").pop();
// [RunSummary field, label, scale to the unit shown, unit]
const observables = [
  ["penetration_depth_m", "δ", 1000, "mm"],
  ["crater_diameter_m", "D_c", 1000, "mm"],
  ["crater_diameter_zero_m", "D_0", 1000, "mm"],
  ["stopping_time_s", "t_c", 1000, "ms"],
  ["stopping_time_90_s", "t_90", 1000, "ms"],
  ["peak_acceleration_g", "a_y,peak / g", 1, ""],
  ["rebound_m", "rebound", 1000, "mm"],
  ["impact_speed_m_s", "V_p", 1, "m/s"],
  ["packing_fraction", "φ", 1, ""],
];
const chart = studyChart.create("chart-means");
const view = {study: null, me: null, table: null, tableSeq: null, timer: null, busy: false, selected: new Set()};

function text(id, value) {
  document.getElementById(id).textContent = value;
}

function ended(state) {
  return ["SUCCEEDED", "FAILED", "CANCELLED"].includes(state);
}

function showStudy(study) {
  const badge = document.getElementById("study-state");
  badge.textContent = study.state;
  badge.className = `state ${study.state.toLowerCase()}`;
  text("study-id", study.id);
  text("study-name", study.name);
  text("study-owner", study.owner);
  text("study-shape", `${study.points} points × ${study.replicas} replicas = ${study.members_total} members`);
  const why = document.getElementById("study-reason");
  why.textContent = study.reason || "";
  why.hidden = !study.reason;
  const done = study.members_succeeded + study.members_failed + study.members_cancelled;
  document.getElementById("progress").value = study.members_total ? done / study.members_total : 0;
  text("progress-text", `${study.members_succeeded} succeeded, ${study.members_running} running, ` +
       `${study.members_queued} queued, ${study.members_failed} failed, ${study.members_cancelled} cancelled ` +
       `of ${study.members_total}`);
  const mine = view.me && (view.me.admin || view.me.user === study.owner);
  document.getElementById("cancel").hidden = !(mine && !ended(study.state));
  // The study's HDF5 file (every run's summary and series, as DownloadStudy): once it has ended.
  const h5 = document.getElementById("download-h5");
  h5.href = `/api/studies/${studyId}/study.h5`;
  h5.hidden = !ended(study.state);
  Object.assign(document.body.dataset, {state: study.state, succeeded: study.members_succeeded});
}

function header(table, names) {
  const row = table.tHead.insertRow();
  table.tHead.replaceChildren(row);
  for (const name of names) row.append(Object.assign(document.createElement("th"), {textContent: name}));
}

function showMembers(study) {
  const table = document.getElementById("members");
  const axes = study.axis_names || [];
  header(table, ["", "#", "Point", "Replica", ...axes, "Seed", "Impact x, z (mm)", "Job", "State"]);
  const tbody = table.tBodies[0];
  tbody.replaceChildren();
  for (const m of study.members || []) {
    const row = tbody.insertRow();
    row.dataset.member = String(m.index);
    // A tick box to overlay a succeeded member's kinematics (kept across the page's refreshes).
    const pick = row.insertCell();
    if (m.state === "SUCCEEDED" && m.job_id) {
      const box = Object.assign(document.createElement("input"), {type: "checkbox", checked: view.selected.has(m.index)});
      box.className = "pick";
      box.dataset.member = String(m.index);
      box.addEventListener("change", () => {
        if (box.checked) view.selected.add(m.index); else view.selected.delete(m.index);
        document.getElementById("overlay").disabled = view.selected.size === 0;
      });
      pick.append(box);
    }
    crater.cell(row, String(m.index), "number");
    crater.cell(row, String(m.point), "number");
    crater.cell(row, String(m.replica), "number");
    for (const axis of axes) crater.cell(row, (m.parameters || {})[axis] || "");
    crater.cell(row, String(m.seed), "number");
    crater.cell(row, `${(1000 * m.impact_x_m).toFixed(1)}, ${(1000 * m.impact_z_m).toFixed(1)}`, "number");
    if (m.job_id) crater.linkCell(row, `/jobs/${m.job_id}`, m.job_id);
    else crater.cell(row, "–");
    crater.cell(row, m.state, `state ${m.state.toLowerCase()}`).title = m.reason;
  }
}

// A cell "mean ± se" holding the exact numbers of the API (SI units) in data-mean, data-se, data-n.
function statisticCell(row, s, scale, id) {
  const n = s ? s.n : 0;
  // One run has no spread: its mean alone (the API's se is 0 by convention).
  const mean = n > 0 ? (crater.num(s.mean) * scale).toPrecision(4) : "–";
  const shown = n > 1 ? `${mean} ± ${(crater.num(s.se) * scale).toPrecision(2)}` : mean;
  const cell = crater.cell(row, shown, "number");
  cell.id = id;
  if (n > 0) Object.assign(cell.dataset, {mean: String(s.mean), se: String(s.se), sd: String(s.sd), n: String(n)});
  return cell;
}

function showPoints(table) {
  const element = document.getElementById("points");
  const axes = table.axis_names || [];
  header(element, ["Point", ...axes, "n", ...observables.map(([, label, , unit]) => (unit ? `${label} (${unit})` : label))]);
  const tbody = element.tBodies[0];
  tbody.replaceChildren();
  for (const p of table.points) {
    const row = tbody.insertRow();
    row.dataset.point = String(p.point);
    crater.cell(row, String(p.point), "number");
    for (const axis of axes) crater.cell(row, (p.parameters || {})[axis] || "");
    crater.cell(row, String(p.n), "number").dataset.n = String(p.n);
    for (const [name, , scale] of observables) statisticCell(row, (p.observables || {})[name], scale, `point-${p.point}-${name}`);
  }
}

function showAllObservables(table) {
  const element = document.getElementById("all-observables");
  header(element, ["Observable", ...table.points.map((p) => `point ${p.point}`)]);
  const tbody = element.tBodies[0];
  tbody.replaceChildren();
  for (const name of table.observable_names || []) {
    const row = tbody.insertRow();
    crater.cell(row, name, "mono");
    for (const p of table.points) {
      const s = (p.observables || {})[name];
      const n = s ? s.n : 0;
      const mean = n > 0 ? crater.num(s.mean).toPrecision(5) : "–";
      crater.cell(row, n > 1 ? `${mean} ± ${crater.num(s.se).toPrecision(2)}, ${crater.num(s.sd).toPrecision(2)}` : mean, "number");
    }
  }
}

function selectedObservable() {
  const name = document.getElementById("observable").value;
  return observables.find(([field]) => field === name) || observables[0];
}

function showChart() {
  if (!view.table) return;
  document.body.dataset.chartPoints = String(studyChart.show(chart, view.table, selectedObservable()));
}

// The table as CSV in SI units, one row per point, as `crater study table --points --csv`
// writes it: point, n, the axes' values, then mean, sd and se of every observable; numbers in
// their shortest exact form, nan where a statistic is undefined (sd and se for n < 2).
function tableCsv(table) {
  const axes = table.axis_names || [];
  const names = table.observable_names || [];
  const number = (v, defined) => {
    const x = crater.num(v);
    return defined && Number.isFinite(x) ? String(x) : "nan";
  };
  const lines = [["point", "n", ...axes, ...names.flatMap((n) => [`${n}_mean`, `${n}_sd`, `${n}_se`])].join(",")];
  for (const p of table.points) {
    const cells = [String(p.point), String(p.n)];
    for (const a of axes) cells.push(`"${String((p.parameters || {})[a] || "").replace(/"/g, '""')}"`);
    for (const name of names) {
      const st = (p.observables || {})[name] || {n: 0};
      cells.push(number(st.mean, st.n > 0), number(st.sd, st.n > 1), number(st.se, st.n > 1));
    }
    lines.push(cells.join(","));
  }
  return lines.join("\n") + "\n";
}

// Runs that SUCCEEDED but measured nothing (δ ≤ 0 or no crater: the solver's "physically
// empty" warnings) are counted in the means like any other; say so above the table.
function showEmptyRuns(table) {
  const empty = (table.runs || []).filter((r) => ((r.summary && r.summary.warnings) || []).some((w) => w.startsWith("physically empty")));
  const p = document.getElementById("empty-runs");
  p.textContent = empty.length === 0 ? "" : `warning: ${empty.length} of ${table.runs.length} runs are physically empty ` +
      `(δ ≤ 0 or no crater): members ${empty.map((r) => r.member.index).join(", ")}`;
  p.hidden = empty.length === 0;
  document.body.dataset.emptyRuns = String(empty.length);
}

function offerCsv(table) {
  const link = document.getElementById("download-csv");
  if (link.href) URL.revokeObjectURL(link.href);
  link.href = URL.createObjectURL(new Blob([tableCsv(table)], {type: "text/csv"}));
  link.download = `study-${studyId}-points.csv`;
  link.hidden = false;
}

async function showTable(seq) {
  view.table = await crater.getJson(`/api/studies/${studyId}/table`);
  view.tableSeq = seq;
  showPoints(view.table);
  showAllObservables(view.table);
  showEmptyRuns(view.table);
  offerCsv(view.table);
  showChart();
  Object.assign(document.body.dataset, {tableSeq: String(seq), tableComplete: String(Boolean(view.table.complete))});
  text("table-info", `${view.table.complete ? "final" : "live"}, as of study event ${seq}`);
}

async function refresh() {
  if (view.busy) return;  // a slow answer: the next tick waits for it
  view.busy = true;
  try {
    const study = await crater.getJson(`/api/studies/${studyId}`);
    view.study = study;
    document.title = `crater · study ${study.id}`;
    showStudy(study);
    showMembers(study);
    // The table is read after the study, so it is at least as new as the seq it is marked with.
    if (study.last_seq !== view.tableSeq) await showTable(study.last_seq);
    if (ended(study.state) && view.table && view.table.complete) {
      clearInterval(view.timer);
      document.body.dataset.final = "shown";
    }
    crater.showError(null);
  } catch (error) {
    crater.showError(error);
  } finally {
    view.busy = false;
  }
}

async function start() {
  const select = document.getElementById("observable");
  for (const [name, label] of observables) select.append(new Option(label, name));
  select.addEventListener("change", showChart);
  try {
    view.me = await crater.getJson("/api/me");
  } catch (error) {
    crater.showError(error);
  }
  await refresh();
  if (!document.body.dataset.final) view.timer = setInterval(refresh, 2000);
}

document.getElementById("overlay").addEventListener("click", async () => {
  const members = (view.study && view.study.members) || [];
  const axes = (view.study && view.study.axis_names) || [];
  const runs = members.filter((m) => view.selected.has(m.index) && m.job_id).map((m) => ({
    jobId: m.job_id,
    label: `#${m.index} ${axes.map((a) => `${a}=${(m.parameters || {})[a]}`).join(" ")} r${m.replica}`.trim(),
  }));
  document.getElementById("overlay-section").hidden = false;
  text("overlay-info", `loading ${runs.length} run(s)`);
  try {
    const counts = await overlay.show(runs);
    text("overlay-info", `${runs.length} run(s): ${runs.map((r) => r.jobId).join(", ")}`);
    Object.assign(document.body.dataset, {overlayRuns: String(runs.length), overlayPoints: counts.join(" ")});
  } catch (error) {
    crater.showError(error);
  }
});

document.getElementById("cancel").addEventListener("click", async () => {
  try {
    showStudy(await crater.post(`/api/studies/${studyId}/cancel`));
    await refresh();
  } catch (error) {
    crater.showError(error);
  }
});

start();
