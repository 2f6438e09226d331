// Heat maps on a canvas, one pixel per cell scaled up by CSS: the θ slices (log scale, as θ
// spans decades between the splash and the quiet bed) and the crater's height change
// (diverging about zero). Chart.js has no heat map; the colour of a cell is all there is to draw.
"use strict";

const heatmap = {
  // Viridis-like ramp, t in [0, 1].
  sequential(t) {
    const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
    const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
    const i = Math.min(Math.floor(x), stops.length - 2);
    const f = x - i;
    return stops[i].map((c, k) => Math.round(c + f * (stops[i + 1][k] - c)));
  },

  // Blue below zero, white at zero, red above; t in [−1, 1].
  diverging(t) {
    const s = Math.min(Math.abs(t), 1);
    const fade = Math.round(255 * (1 - s));
    return t < 0 ? [fade, fade, 255] : [255, fade, fade];
  },

  // values[j * nx + i], row j = 0 at the bottom; colour(v) → [r, g, b] or null (transparent).
  draw(canvas, nx, ny, values, colour) {
    canvas.width = nx;
    canvas.height = ny;
    const context = canvas.getContext("2d");
    const image = context.createImageData(nx, ny);
    for (let j = 0; j < ny; ++j) {
      for (let i = 0; i < nx; ++i) {
        const rgb = colour(values[j * nx + i]);
        const p = 4 * ((ny - 1 - j) * nx + i);
        if (!rgb) continue;
        image.data.set([rgb[0], rgb[1], rgb[2], 255], p);
      }
    }
    context.putImageData(image, 0, 0);
  },

  // A θ slice on a log scale from its largest value down three decades.
  drawTheta(canvas, slice) {
    const theta = (slice.theta_m2_s2 || []).map(Number);
    const top = theta.reduce((m, v) => (v > m ? v : m), 1e-300);
    const bottom = top * 1e-3;
    const colour = (v) => (v > 0 ? heatmap.sequential(Math.log10(v / bottom) / 3) : [20, 20, 30]);
    heatmap.draw(canvas, slice.nx, slice.ny, theta, colour);
    return {bottom, top};
  },

  drawCrater(canvas, map) {
    const values = map.height_change_m;
    const extent = values.reduce((m, v) => (v !== null && Math.abs(v) > m ? Math.abs(v) : m), 1e-12);
    heatmap.draw(canvas, map.grid.nx, map.grid.nz, values, (v) => (v === null ? null : heatmap.diverging(v / extent)));
    return extent;
  },
};
