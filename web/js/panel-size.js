// @ts-check
// Plot sizes follow their grid: one ResizeObserver per grid sets every plot's width.

/**
 * @param {HTMLElement} grid element laid out as a CSS grid of panels
 * @param {() => {plot: import('../vendor/uPlot.esm.js'), el: HTMLElement}[]} panels current panels
 * @param {number} height plot height (px)
 * @returns {() => void} applies the sizes now
 */
export function followGridWidth(grid, panels, height) {
  const apply = () => {
    for (const { plot, el } of panels()) {
      const w = Math.max(200, Math.floor(el.clientWidth));
      if (plot && (plot.width !== w || plot.height !== height)) plot.setSize({ width: w, height });
    }
  };
  const ro = new ResizeObserver(() => apply());
  ro.observe(grid);
  return apply;
}
