// uPlot plugin: natural frequencies of the linearised model as labelled vertical lines.

import { modeColor, PINNED_COLOR } from './palette.js';

/**
 * @param {() => {modes: object[], pinnedModes: object[]}} source the modes to draw, read on every redraw
 */
export function modeMarkersPlugin(source) {
  return {
    hooks: {
      draw: [
        (u) => {
          const { modes, pinnedModes } = source();
          const ctx = u.ctx;
          const { left, top, width, height } = u.bbox;
          const px = devicePixelRatio || 1;
          ctx.save();
          ctx.beginPath();
          ctx.rect(left, top, width, height);
          ctx.clip();
          const draw = (mode, color, dash, labelRow) => {
            const f = modeFrequency(mode);
            if (!(f > 0) || f < u.scales.x.min || f > u.scales.x.max) return;
            const x = Math.round(u.valToPos(f, 'x', true)) + 0.5;
            ctx.strokeStyle = color;
            ctx.lineWidth = 1.25 * px;
            ctx.setLineDash(dash.map((d) => d * px));
            ctx.beginPath();
            ctx.moveTo(x, top);
            ctx.lineTo(x, top + height);
            ctx.stroke();
            if (labelRow !== null) {
              ctx.setLineDash([]);
              ctx.font = `${11 * px}px system-ui, sans-serif`;
              ctx.textBaseline = 'top';
              const label = `${mode.name} ${f.toFixed(f < 10 ? 2 : 1)} Hz`;
              const w = ctx.measureText(label).width;
              const tx = x + 3 * px + w > left + width ? x - 3 * px - w : x + 3 * px;
              const ty = top + (3 + 13 * labelRow) * px;
              // A light box keeps the label legible over the curve.
              ctx.fillStyle = 'rgba(255,255,255,0.85)';
              ctx.fillRect(tx - 2 * px, ty - 1 * px, w + 4 * px, 13 * px);
              ctx.fillStyle = color;
              ctx.fillText(label, tx, ty);
            }
          };
          (pinnedModes ?? []).forEach((m) => draw(m, PINNED_COLOR, [2, 3], null));
          (modes ?? []).forEach((m, i) => draw(m, modeColor(m.name), [6, 3], i % 3));
          ctx.restore();
        },
      ],
    },
  };
}

/** The frequency a marker stands at: the undamped natural frequency. */
export function modeFrequency(mode) {
  return mode.natural_frequency_hz ?? mode.frequency_hz ?? mode.frequency;
}
