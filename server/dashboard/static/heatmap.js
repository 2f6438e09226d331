// Heat maps on a canvas with axes in mm and a colour bar: the θ slices and the crater's height
// change. The palettes and scales are the Python plots' (crater_client.plots): θ in matplotlib's
// "inferno" on a square-root scale from 0 to the slice's largest value (PowerNorm, γ = ½), the
// height change in "RdBu_r" symmetric about zero. Chart.js has no heat map, so the cells, axes
// and colour bar are drawn here. What was drawn is left in the canvas's data-* attributes
// (the colour bar's range, the axes' extents) for the browser test.
"use strict";

const heatmap = {
  // matplotlib's colormaps sampled at 11 points (t = 0, 0.1, ..., 1), interpolated linearly.
  palettes: {
    inferno: [[0, 0, 4], [22, 11, 57], [66, 10, 104], [106, 23, 110], [147, 38, 103], [188, 55, 84],
              [221, 81, 58], [243, 120, 25], [252, 165, 10], [246, 215, 70], [252, 255, 164]],
    RdBu_r: [[5, 48, 97], [32, 101, 171], [67, 147, 195], [144, 196, 221], [209, 229, 240],
             [247, 246, 246], [253, 219, 199], [243, 164, 129], [214, 96, 77], [177, 24, 43],
             [103, 0, 31]],
  },

  // The colour of t in [0, 1] in a palette.
  colour(palette, t) {
    const stops = heatmap.palettes[palette];
    const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
    const i = Math.min(Math.floor(x), stops.length - 2);
    const f = x - i;
    return stops[i].map((c, k) => Math.round(c + f * (stops[i + 1][k] - c)));
  },

  // About `count` round tick values between lo and hi.
  ticks(lo, hi, count) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / count;
    const power = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * power).find((s) => s >= raw) || raw;
    const out = [];
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      out.push(Math.abs(v) < 1e-9 * step ? 0 : v);
    }
    return out;
  },

  label(v) {
    const a = Math.abs(v);
    if (a === 0) return "0";
    if (a >= 1e4 || a < 1e-2) return v.toExponential(1);
    return String(Number(v.toPrecision(3)));
  },

  // Draws grid values (values[j * nx + i], row j = 0 at the bottom) on `canvas` with axes and a
  // colour bar. m: {nx, ny, values, x0, y0, cell (mm), xLabel, yLabel, palette, toUnit(v) →
  // t in [0, 1] or null (no data: left white), barMin, barMax, barTicks (values), barLabel}.
  render(canvas, m) {
    const left = 62, right = 96, top = 12, bottom = 46;
    const plotWidth = 560;
    const plotHeight = Math.max(40, Math.min(620, Math.round(plotWidth * m.ny / m.nx)));
    canvas.width = left + plotWidth + right;
    canvas.height = top + plotHeight + bottom;
    const context = canvas.getContext("2d");
    context.fillStyle = "#fff";
    context.fillRect(0, 0, canvas.width, canvas.height);
    // The cells, one pixel each on a canvas of their own, scaled up without smoothing.
    const cells = document.createElement("canvas");
    cells.width = m.nx;
    cells.height = m.ny;
    const image = cells.getContext("2d").createImageData(m.nx, m.ny);
    for (let j = 0; j < m.ny; ++j) {
      for (let i = 0; i < m.nx; ++i) {
        const t = m.toUnit(m.values[j * m.nx + i]);
        const p = 4 * ((m.ny - 1 - j) * m.nx + i);
        const rgb = t === null ? [255, 255, 255] : heatmap.colour(m.palette, t);
        image.data.set([rgb[0], rgb[1], rgb[2], 255], p);
      }
    }
    cells.getContext("2d").putImageData(image, 0, 0);
    context.imageSmoothingEnabled = false;
    context.drawImage(cells, left, top, plotWidth, plotHeight);
    context.strokeStyle = "#444";
    context.strokeRect(left + 0.5, top + 0.5, plotWidth, plotHeight);
    // Axes in mm.
    const x1 = m.x0 + m.nx * m.cell, y1 = m.y0 + m.ny * m.cell;
    context.fillStyle = "#222";
    context.font = "12px system-ui, sans-serif";
    context.textAlign = "center";
    context.textBaseline = "top";
    for (const v of heatmap.ticks(m.x0, x1, 6)) {
      const x = left + (v - m.x0) / (x1 - m.x0) * plotWidth;
      context.fillRect(Math.round(x), top + plotHeight, 1, 5);
      context.fillText(heatmap.label(v), x, top + plotHeight + 7);
    }
    context.fillText(m.xLabel, left + plotWidth / 2, top + plotHeight + 26);
    context.textAlign = "right";
    context.textBaseline = "middle";
    for (const v of heatmap.ticks(m.y0, y1, Math.max(2, Math.round(6 * plotHeight / plotWidth)))) {
      const y = top + plotHeight - (v - m.y0) / (y1 - m.y0) * plotHeight;
      context.fillRect(left - 5, Math.round(y), 5, 1);
      context.fillText(heatmap.label(v), left - 7, y);
    }
    context.save();
    context.translate(14, top + plotHeight / 2);
    context.rotate(-Math.PI / 2);
    context.textAlign = "center";
    context.fillText(m.yLabel, 0, 0);
    context.restore();
    // The colour bar.
    const barLeft = left + plotWidth + 14, barWidth = 14;
    for (let y = 0; y < plotHeight; ++y) {
      const rgb = heatmap.colour(m.palette, 1 - (y + 0.5) / plotHeight);
      context.fillStyle = `rgb(${rgb[0]},${rgb[1]},${rgb[2]})`;
      context.fillRect(barLeft, top + y, barWidth, 1);
    }
    context.strokeRect(barLeft + 0.5, top + 0.5, barWidth, plotHeight);
    context.fillStyle = "#222";
    context.textAlign = "left";
    context.textBaseline = "middle";
    // Each tick where its value's colour is (on the square-root scale of θ, at √(v / top)).
    for (const v of m.barTicks) {
      const y = top + plotHeight - m.toUnit(v) * plotHeight;
      context.fillRect(barLeft + barWidth, Math.round(y), 4, 1);
      context.fillText(heatmap.label(v), barLeft + barWidth + 6, y);
    }
    context.save();
    context.translate(canvas.width - 10, top + plotHeight / 2);
    context.rotate(-Math.PI / 2);
    context.textAlign = "center";
    context.fillText(m.barLabel, 0, 0);
    context.restore();
    Object.assign(canvas.dataset, {
      barMin: String(m.barMin), barMax: String(m.barMax), barLabel: m.barLabel,
      xRange: `${m.x0} ${x1}`, yRange: `${m.y0} ${y1}`, xLabel: m.xLabel, yLabel: m.yLabel,
      palette: m.palette,
    });
  },

  // A θ slice: inferno on a square-root scale from 0 to its largest value, as plot_temperature.
  drawTheta(canvas, slice) {
    const theta = (slice.theta_m2_s2 || []).map(Number);
    const top = theta.reduce((m, v) => (v > m ? v : m), 0) || 1;
    const unit = (v) => Math.sqrt(Math.min(Math.max(v, 0), top) / top);
    heatmap.render(canvas, {
      nx: slice.nx, ny: slice.ny, values: theta, palette: "inferno",
      x0: 1000 * crater.num(slice.origin_x_m), y0: 1000 * crater.num(slice.origin_y_m),
      cell: 1000 * crater.num(slice.cell_m), xLabel: "x (mm)", yLabel: "y (mm)",
      toUnit: unit, barMin: 0, barMax: top, barLabel: "θ (m²/s²)",
      // Ticks at round values of θ, placed on the square-root scale.
      barTicks: heatmap.ticks(0, top, 5).filter((v) => v <= top),
    });
    return {bottom: 0, top};
  },

  // The crater's height change: RdBu_r symmetric about zero, in mm, as plot_crater.
  drawCrater(canvas, map) {
    const values = map.height_change_m.map((v) => (v === null ? null : 1000 * Number(v)));
    const extent = values.reduce((m, v) => (v !== null && Math.abs(v) > m ? Math.abs(v) : m), 0) || 1e-9;
    const unit = (v) => (v === null || Number.isNaN(v) ? null : 0.5 + 0.5 * Math.max(-1, Math.min(1, v / extent)));
    heatmap.render(canvas, {
      nx: map.grid.nx, ny: map.grid.nz, values, palette: "RdBu_r",
      x0: 1000 * map.grid.origin_x_m, y0: 1000 * map.grid.origin_z_m, cell: 1000 * map.grid.cell_m,
      xLabel: "x (mm)", yLabel: "z (mm)", toUnit: unit, barMin: -extent, barMax: extent,
      barLabel: "height change (mm)", barTicks: heatmap.ticks(-extent, extent, 6),
    });
    return extent / 1000;
  },
};
