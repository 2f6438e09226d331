// The prepared beds of the bed cache.
"use strict";

async function showBeds() {
  try {
    const list = await crater.getJson("/api/beds");
    const beds = list.beds || [];
    const tbody = document.querySelector("#beds tbody");
    tbody.replaceChildren();
    for (const bed of beds) {
      const row = tbody.insertRow();
      crater.cell(row, bed.bed_hash, "mono");
      crater.cell(row, crater.num(bed.grains).toLocaleString(), "number");
      crater.cell(row, crater.num(bed.inserted_grains).toLocaleString(), "number");
      crater.cell(row, bed.packing_fraction.toFixed(4), "number");
      crater.cell(row, (1000 * bed.bed_height_m).toFixed(1), "number");
      crater.cell(row, (1000 * bed.container_diameter_m).toFixed(1), "number");
      crater.cell(row, bed.prepared_time ? new Date(bed.prepared_time).toLocaleString() : "–");
    }
    document.getElementById("empty").hidden = beds.length > 0;
  } catch (error) {
    crater.showError(error);
  }
}

showBeds();
