// The study list: your studies (an admin's: everyone's), refreshed every two seconds.
"use strict";

function studyRow(tbody, study) {
  const row = tbody.insertRow();
  row.dataset.studyId = study.id;
  crater.linkCell(row, `/studies/${study.id}`, study.id);
  crater.cell(row, study.name);
  crater.cell(row, study.owner);
  crater.cell(row, study.state, `state ${study.state.toLowerCase()}`).title = study.reason;
  crater.cell(row, `${study.points} × ${study.replicas}`, "number");
  crater.cell(row, `${study.members_succeeded} / ${study.members_total}`, "number");
  crater.cell(row, String(study.members_running), "number");
  crater.cell(row, String(study.members_queued), "number");
  crater.cell(row, String(study.members_failed + study.members_cancelled), "number");
  crater.cell(row, crater.timestamp(study.create_time));
}

async function refresh() {
  try {
    const [me, list] = await Promise.all([crater.getJson("/api/me"), crater.getJson("/api/studies")]);
    document.getElementById("user").textContent = me.user + (me.admin ? " (admin)" : "");
    document.getElementById("scope").textContent = me.admin ? "everyone's" : "yours";
    const studies = list.studies || [];
    const tbody = document.querySelector("#studies tbody");
    tbody.replaceChildren();
    studies.forEach((study) => studyRow(tbody, study));
    document.getElementById("empty").hidden = studies.length > 0;
    crater.showError(null);
  } catch (error) {
    crater.showError(error);
  }
}

refresh();
setInterval(refresh, 2000);
