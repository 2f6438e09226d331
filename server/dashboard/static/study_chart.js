// The study page's chart: the means of one observable against the study's first axis, one line
// per combination of the other axes' values, with ± standard-error bars. Debian's Chart.js 3.9
// has no error-bar chart type, so a small plugin draws them (and widens the y scale to hold
// them); each point carries its se beside x and y.
"use strict";

const studyChart = {
  palette: ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"],

  errorBars: {
    id: "errorBars",
    afterDataLimits(chart, args) {
      const scale = args.scale;
      if (!scale || scale.axis !== "y") return;
      for (const dataset of chart.data.datasets) {
        for (const p of dataset.data) {
          if (!(p.se > 0)) continue;
          scale.min = Math.min(scale.min, p.y - p.se);
          scale.max = Math.max(scale.max, p.y + p.se);
        }
      }
    },
    afterDatasetsDraw(chart) {
      const {ctx} = chart;
      const y = chart.scales.y;
      ctx.save();
      chart.data.datasets.forEach((dataset, i) => {
        const meta = chart.getDatasetMeta(i);
        if (meta.hidden) return;
        ctx.strokeStyle = dataset.borderColor;
        ctx.lineWidth = 1.5;
        meta.data.forEach((element, j) => {
          const p = dataset.data[j];
          if (!p || !(p.se > 0)) return;
          const top = y.getPixelForValue(p.y + p.se);
          const bottom = y.getPixelForValue(p.y - p.se);
          ctx.beginPath();
          ctx.moveTo(element.x, top);
          ctx.lineTo(element.x, bottom);
          for (const end of [top, bottom]) {
            ctx.moveTo(element.x - 4, end);
            ctx.lineTo(element.x + 4, end);
          }
          ctx.stroke();
        });
      });
      ctx.restore();
    },
  },

  create(canvasId) {
    return new Chart(document.getElementById(canvasId), {
      type: "line",
      data: {datasets: []},
      plugins: [studyChart.errorBars],
      options: {
        animation: false,
        parsing: false,
        maintainAspectRatio: false,
        scales: {x: {type: "linear", title: {display: true}}, y: {title: {display: true}}},
        plugins: {legend: {display: false}, title: {display: true}},
      },
    });
  },

  // An axis value as the table gives it (JSON text, or a case's label) as a number, or NaN.
  numeric(text) {
    try {
      const value = JSON.parse(text);
      return typeof value === "number" ? value : NaN;
    } catch (error) {
      return NaN;
    }
  },

  // x of each point: the first axis's value when every value is a number, otherwise the
  // position of its label among the axis's distinct values (the ticks show the labels).
  xPositions(table) {
    const axis = (table.axis_names || [])[0];
    const texts = table.points.map((p) => (axis ? (p.parameters || {})[axis] : String(p.point)));
    const numbers = texts.map(studyChart.numeric);
    if (numbers.every(Number.isFinite)) return {axis: axis || "point", x: numbers, labels: null};
    const labels = [...new Set(texts)];
    return {axis, x: texts.map((t) => labels.indexOf(t)), labels};
  },

  // Shows observable [name, label, scale, unit] of the table; points without a succeeded run
  // (n = 0) have no mean yet and are left out.
  show(chart, table, observable) {
    const [name, label, scale, unit] = observable;
    const {axis, x, labels} = studyChart.xPositions(table);
    const others = (table.axis_names || []).slice(1);
    const series = new Map();
    table.points.forEach((p, i) => {
      const key = others.map((a) => `${a} = ${(p.parameters || {})[a]}`).join(", ");
      if (!series.has(key)) series.set(key, []);
      const s = (p.observables || {})[name];
      if (p.n > 0 && s) series.get(key).push({x: x[i], y: crater.num(s.mean) * scale, se: crater.num(s.se) * scale});
    });
    chart.data.datasets = [...series].map(([key, data], i) => {
      const colour = studyChart.palette[i % studyChart.palette.length];
      data.sort((a, b) => a.x - b.x);
      return {label: key || label, data, borderColor: colour, backgroundColor: colour, borderWidth: 1.5, pointRadius: 4};
    });
    // The whole axis's extent from the start (points without a mean too), padded so the end
    // points' bars are not cut: the frame stays put while the chart fills in.
    const low = Math.min(...x), high = Math.max(...x);
    const pad = high > low ? 0.06 * (high - low) : Math.abs(low) * 0.1 || 1;
    Object.assign(chart.options.scales.x, {min: low - pad, max: high + pad});
    chart.options.scales.x.title.text = axis;
    chart.options.scales.x.ticks = labels ? {stepSize: 1, callback: (v) => labels[v] ?? ""} : {};
    chart.options.scales.y.title.text = unit ? `${label} (${unit})` : label;
    chart.options.plugins.title.text = `${label}: mean ± standard error`;
    chart.options.plugins.legend.display = others.length > 0;
    chart.update("none");
    return chart.data.datasets.reduce((total, d) => total + d.data.length, 0);
  },
};
