// The job page's Chart.js line charts: depth, V_y and a_y/g against time since first touch,
// growing as kinematics batches arrive, and the crater's azimuthal profile once finished.
"use strict";

const plots = {
  line(canvasId, label, yTitle, colour) {
    return new Chart(document.getElementById(canvasId), {
      type: "line",
      data: {datasets: [{label, data: [], borderColor: colour, borderWidth: 1.5, pointRadius: 0}]},
      options: crater.timeChartOptions(label, yTitle, {display: false}),
    });
  },

  kinematicsCharts() {
    return {
      depth: plots.line("chart-depth", "Penetration depth", "depth (mm)", "#1f77b4"),
      velocity: plots.line("chart-velocity", "Vertical velocity V_y", "V_y (m/s)", "#d62728"),
      acceleration: plots.line("chart-acceleration", "Vertical acceleration a_y/g", "a_y / g", "#2ca02c"),
    };
  },

  // Appends one batch (flattened x, y, z vectors). diameter and gravity come from the spec.
  appendKinematics(charts, batch, diameter, gravity) {
    const times = batch.time_s || [];
    const position = batch.position_m || [];
    const velocity = batch.velocity_m_s || [];
    const acceleration = batch.acceleration_m_s2 || [];
    for (let i = 0; i < times.length; ++i) {
      const t = 1000 * crater.num(times[i]);
      // y = 0 is the bed's free surface; depth is how far the projectile's bottom is below it.
      charts.depth.data.datasets[0].data.push({x: t, y: 1000 * (diameter / 2 - crater.num(position[3 * i + 1]))});
      charts.velocity.data.datasets[0].data.push({x: t, y: crater.num(velocity[3 * i + 1])});
      charts.acceleration.data.datasets[0].data.push({x: t, y: crater.num(acceleration[3 * i + 1]) / gravity});
    }
    return times.length;
  },

  // Redraws at most once per animation frame, however fast batches arrive.
  scheduleUpdate(charts) {
    if (plots.pending) return;
    plots.pending = true;
    requestAnimationFrame(() => {
      plots.pending = false;
      Object.values(charts).forEach((chart) => chart.update("none"));
    });
  },

  profile(profile) {
    const chart = plots.line("chart-profile", "Azimuthal crater profile", "height change (mm)", "#9467bd");
    chart.options.scales.x.title.text = "distance from the projectile axis (mm)";
    chart.data.datasets[0].data = profile.radius_m.map((r, i) => ({
      x: 1000 * r,
      y: profile.height_change_m[i] === null ? null : 1000 * profile.height_change_m[i],
    }));
    chart.update("none");
    return chart;
  },
};
