// The study page's overlay: the V_y, a_y/g and depth histories of the members the user ticked,
// one line per run in the palette of the Python plots (matplotlib's tab10), read from each
// member job's event log (the same Server-Sent Events as its own page; a finished job's stream
// ends with its final state).
"use strict";

const overlay = {
  charts: null,

  chart(canvasId, title, yTitle) {
    return new Chart(document.getElementById(canvasId), {
      type: "line",
      data: {datasets: []},
      options: crater.timeChartOptions(title, yTitle, {display: true, labels: {boxWidth: 12}}),
    });
  },

  ensureCharts() {
    if (overlay.charts) return overlay.charts;
    overlay.charts = {
      velocity: overlay.chart("overlay-velocity", "Vertical velocity V_y", "V_y (m/s)"),
      acceleration: overlay.chart("overlay-acceleration", "Vertical acceleration a_y/g", "a_y / g"),
      depth: overlay.chart("overlay-depth", "Penetration depth δ(t)", "depth (mm)"),
    };
    return overlay.charts;
  },

  // The job's kinematics as {t (ms), vy (m/s), ay (g), depth (mm)} arrays, from its event log.
  async kinematics(jobId) {
    const job = await crater.getJson(`/api/jobs/${jobId}`);
    const spec = JSON.parse(job.spec_json);
    const diameter = (spec.projectile && spec.projectile.diameter) || 0.015;
    const gravity = (spec.numerics && spec.numerics.gravity) || 9.81;
    const series = {t: [], vy: [], ay: [], depth: []};
    await new Promise((resolve, reject) => {
      const source = new EventSource(`/api/jobs/${jobId}/events?after=0`);
      let last = 0;
      source.onmessage = (message) => {
        const seq = Number(message.lastEventId);
        if (seq <= last) return;  // a resumed stream never repeats, but be safe
        last = seq;
        const event = JSON.parse(message.data);
        if (event.kinematics) {
          const b = event.kinematics;
          const times = b.time_s || [];
          for (let i = 0; i < times.length; ++i) {
            series.t.push(1000 * crater.num(times[i]));
            series.vy.push(crater.num(b.velocity_m_s[3 * i + 1]));
            series.ay.push(crater.num(b.acceleration_m_s2[3 * i + 1]) / gravity);
            series.depth.push(1000 * (diameter / 2 - crater.num(b.position_m[3 * i + 1])));
          }
        } else if (event.state && ["SUCCEEDED", "FAILED", "CANCELLED"].includes(event.state.state)) {
          source.close();
          resolve();
        }
      };
      source.onerror = () => {
        if (source.readyState === EventSource.CLOSED) {
          source.close();
          if (series.t.length > 0) resolve(); else reject(new Error(`no kinematics in job ${jobId}'s log`));
        }
      };
    });
    return series;
  },

  // Draws the runs [{label, jobId}] overlaid; returns the points drawn per run.
  async show(runs) {
    const charts = overlay.ensureCharts();
    for (const chart of Object.values(charts)) chart.data.datasets = [];
    const counts = [];
    for (const [k, run] of runs.entries()) {
      const s = await overlay.kinematics(run.jobId);
      const colour = studyChart.palette[k % studyChart.palette.length];
      for (const [key, chart] of Object.entries({vy: charts.velocity, ay: charts.acceleration, depth: charts.depth})) {
        chart.data.datasets.push({
          label: run.label, borderColor: colour, backgroundColor: colour, borderWidth: 1.3, pointRadius: 0,
          data: s.t.map((t, i) => ({x: t, y: s[key][i]})),
        });
      }
      counts.push(s.t.length);
    }
    for (const chart of Object.values(charts)) chart.update("none");
    return counts;
  },
};
