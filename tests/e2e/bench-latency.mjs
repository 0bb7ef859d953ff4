// Bench (not a test): in the browser, against the real server, measures
//  - the time from a slider change to the first plotted chunk and to the full result of a
//    default 10 s run (median over several changes), and
//  - the redraw frame rate while a slider is dragged continuously.
// Usage: node tests/e2e/bench-latency.mjs [repetitions] [drag seconds]

import { startServer, launchBrowser, openPage, waitForRuns } from './harness.mjs';

const repetitions = Number(process.argv[2] ?? 5);
const dragSeconds = Number(process.argv[3] ?? 4);

const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  return { n: s.length, min: s[0], median: q(0.5), max: s[s.length - 1] };
};
const fmt = (o) => `median ${o.median.toFixed(0)} ms (min ${o.min.toFixed(0)}, max ${o.max.toFixed(0)}, n = ${o.n})`;

const server = await startServer();
const browser = await launchBrowser();
try {
  const { page } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);

  const firstPlot = [];
  const fullPlot = [];
  const firstChunk = [];
  const serverWall = [];
  const chunkToPlot = [];
  const resultToPlot = [];
  for (let i = 0; i < repetitions; i++) {
    const value = 2300 + 10 * (i + 1); // a new run each time, close to the default
    const done = await page.evaluate(async (v) => {
      const h = window.__hddas;
      const before = h.runsCompleted;
      const slider = document.querySelector('[data-testid="slider-damping_ns_per_m"]');
      const t0 = performance.now();
      slider.value = String(v);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      slider.dispatchEvent(new Event('change', { bubbles: true }));
      const id = h.pendingId;
      while (!(h.runsCompleted > before && h.runLog.get(id)?.fullPlottedAt)) await new Promise((r) => setTimeout(r, 5));
      const e = h.runLog.get(id);
      return {
        firstChunk: e.firstChunkAt - t0,
        firstPlot: e.firstPlottedAt - t0,
        fullPlot: e.fullPlottedAt - t0,
        wall: h.lastResult().wall_time_s * 1e3,
        chunkToPlot: e.firstPlottedAt - e.firstChunkAt,
        resultToPlot: e.fullPlottedAt - e.resultAt,
      };
    }, value);
    firstChunk.push(done.firstChunk);
    firstPlot.push(done.firstPlot);
    fullPlot.push(done.fullPlot);
    serverWall.push(done.wall);
    chunkToPlot.push(done.chunkToPlot);
    resultToPlot.push(done.resultToPlot);
  }

  const idleFps = await page.evaluate(async () => {
    const frames = [];
    await new Promise((resolve) => {
      const tick = (t) => {
        frames.push(t);
        if (frames.length < 90) requestAnimationFrame(tick);
        else resolve();
      };
      requestAnimationFrame(tick);
    });
    return (frames.length - 1) / ((frames[frames.length - 1] - frames[0]) / 1000);
  });

  const drag = await page.evaluate(async (seconds) => {
    const h = window.__hddas;
    const slider = document.querySelector('[data-testid="slider-damping_ns_per_m"]');
    const r0 = { ...h.stats };
    const frames = [];
    const t0 = performance.now();
    await new Promise((resolve) => {
      const tick = (t) => {
        frames.push(t);
        const phase = (t - t0) / 1000;
        // Back and forth between 1200 and 3600 N·s/m, one sweep per second.
        const v = 2400 + 1200 * Math.sin(Math.PI * phase);
        slider.value = String(Math.round(v / 10) * 10);
        slider.dispatchEvent(new Event('input', { bubbles: true }));
        if (t - t0 < seconds * 1000) requestAnimationFrame(tick);
        else resolve();
      };
      requestAnimationFrame(tick);
    });
    slider.dispatchEvent(new Event('change', { bubbles: true }));
    const elapsed = (frames[frames.length - 1] - frames[0]) / 1000;
    const gaps = frames.slice(1).map((t, i) => t - frames[i]);
    const redraws = h.stats.redraws - r0.redraws;
    return {
      fps: (frames.length - 1) / elapsed,
      redrawsPerS: redraws / elapsed,
      meanRedrawMs: (h.stats.redrawMsTotal - r0.redrawMsTotal) / Math.max(1, redraws),
      maxRedrawMs: h.stats.redrawMsMax,
      longFrames: gaps.filter((g) => g > 1000 / 30).length,
      frames: frames.length,
      worstFrameMs: Math.max(...gaps),
      sent: [...h.runLog.values()].filter((e) => e.sentAt >= t0).length,
      elapsed,
    };
  }, dragSeconds);

  console.log('HDD-AS Lab dashboard latency (default 10 s run, headless Chromium, real server)');
  console.log(`  slider change → first chunk received : ${fmt(stats(firstChunk))}`);
  console.log(`  slider change → first chunk plotted  : ${fmt(stats(firstPlot))}`);
  console.log(`  slider change → full result plotted  : ${fmt(stats(fullPlot))}`);
  console.log(`  server-reported wall_time_s           : ${fmt(stats(serverWall))}`);
  console.log(`  page only: first chunk → plotted     : ${fmt(stats(chunkToPlot))}`);
  console.log(`  page only: result → plotted          : ${fmt(stats(resultToPlot))}`);
  console.log(`while dragging for ${drag.elapsed.toFixed(1)} s (${drag.sent} runs sent):`);
  console.log(`  idle page (reference): ${idleFps.toFixed(1)} fps`);
  console.log(`  animation frames : ${drag.fps.toFixed(1)} fps (${drag.longFrames} of ${drag.frames} frames over 33 ms, worst ${drag.worstFrameMs.toFixed(0)} ms)`);
  console.log(`  plot redraws     : ${drag.redrawsPerS.toFixed(1)} per s, ${drag.meanRedrawMs.toFixed(1)} ms mean for all 9 time panels (max ${drag.maxRedrawMs.toFixed(1)} ms)`);
} finally {
  await browser.close();
  await server.stop();
}
