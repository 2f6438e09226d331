// The job list: your jobs (an admin's: everyone's), refreshed every two seconds.
"use strict";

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

function jobRow(tbody, job) {
  const row = tbody.insertRow();
  row.dataset.jobId = job.id;
  crater.linkCell(row, `/jobs/${job.id}`, job.id);
  crater.cell(row, job.scene);
  crater.cell(row, job.owner);
  crater.cell(row, job.kind.toLowerCase());
  crater.cell(row, job.state, `state ${job.state.toLowerCase()}`).title = job.reason;
  crater.cell(row, job.grains.toLocaleString(), "number");
  progressCell(row, job);
  crater.cell(row, job.state === "RUNNING" ? crater.duration(job.eta_seconds) : "–", "number");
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
