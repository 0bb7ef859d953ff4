// Bench (not a test): in the browser, against the real server, measures
//  - the time from a slider change to the first plotted chunk and to the full result of a
//    default 10 s run (median over several changes), and
//  - while a slider is dragged continuously (its value moved and an input event sent on every
//    animation frame): the frame rate, the plot redraws, and every frame in which a time panel
//    of the model was blank (no samples) or partial (fewer samples than the whole run, or a
//    drawn curve that does not reach its end), as the page's plots held it at that frame.
// Usage: node tests/e2e/bench-latency.mjs [repetitions] [drag seconds]
// HDDAS_BIN=target/release/hddas runs it against the release server (the figures in docs/performance.md).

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
  const allPlot = [];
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
      // The spectra and responses are drawn on the frames after (a page before they were
      // deferred draws them with the result and never notes it: then this waits 1 s).
      const waitUntil = performance.now() + 1000;
      while (!h.runLog.get(id)?.allPlottedAt && performance.now() < waitUntil) await new Promise((r) => setTimeout(r, 5));
      const e = h.runLog.get(id);
      return {
        firstChunk: e.firstChunkAt - t0,
        firstPlot: e.firstPlottedAt - t0,
        fullPlot: e.fullPlottedAt - t0,
        allPlot: (e.allPlottedAt ?? e.fullPlottedAt) - t0,
        wall: h.lastResult().wall_time_s * 1e3,
        chunkToPlot: e.firstPlottedAt - e.firstChunkAt,
        resultToPlot: e.fullPlottedAt - e.resultAt,
      };
    }, value);
    firstChunk.push(done.firstChunk);
    firstPlot.push(done.firstPlot);
    fullPlot.push(done.fullPlot);
    allPlot.push(done.allPlot);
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
    // The whole run's length, from the complete run the page shows before the drag.
    const full = Math.max(...h.plots().time.map((u) => u.data[0].length));
    const absent = new Set(h.describePlots().filter((p) => p.kind === 'time' && p.absent).map((p) => p.id));
    const ids = h.describePlots().filter((p) => p.kind === 'time').map((p) => p.id);
    let blank = 0;
    let partial = 0;
    const frameState = () => {
      let isBlank = false;
      let isPartial = false;
      h.plots().time.forEach((u, i) => {
        if (absent.has(ids[i])) return;
        const n = u.data[0].length;
        if (n === 0) return (isBlank = true);
        if (n < full) return (isPartial = true);
        for (let s = 1; s < u.data.length; s++) {
          if (u.series[s].show === false) continue;
          const y = u.data[s];
          if (y.length < n || !Number.isFinite(y[n - 1]) || !Number.isFinite(y[0])) isPartial = true;
        }
      });
      if (isBlank) blank++;
      else if (isPartial) partial++;
    };
    const t0 = performance.now();
    await new Promise((resolve) => {
      const tick = (t) => {
        frames.push(t);
        frameState();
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
      completed: [...h.runLog.values()].filter((e) => e.sentAt >= t0 && e.resultAt).length,
      blank,
      partial,
      elapsed,
    };
  }, dragSeconds);

  console.log('HDD-AS Lab dashboard latency (default 10 s run, headless Chromium, real server)');
  console.log(`  slider change → first chunk received : ${fmt(stats(firstChunk))}`);
  console.log(`  slider change → first chunk plotted  : ${fmt(stats(firstPlot))}`);
  console.log(`  slider change → full result plotted  : ${fmt(stats(fullPlot))}`);
  console.log(`  … and its spectra and responses too  : ${fmt(stats(allPlot))}`);
  console.log(`  server-reported wall_time_s           : ${fmt(stats(serverWall))}`);
  console.log(`  page only: first chunk → plotted     : ${fmt(stats(chunkToPlot))}`);
  console.log(`  page only: result → plotted          : ${fmt(stats(resultToPlot))}`);
  console.log(`while dragging for ${drag.elapsed.toFixed(1)} s (${drag.sent} runs sent, ${drag.completed} completed during the drag):`);
  console.log(`  idle page (reference): ${idleFps.toFixed(1)} fps`);
  console.log(`  animation frames : ${drag.fps.toFixed(1)} fps (${drag.longFrames} of ${drag.frames} frames over 33 ms, worst ${drag.worstFrameMs.toFixed(0)} ms)`);
  console.log(`  plot redraws     : ${drag.redrawsPerS.toFixed(1)} per s, ${drag.meanRedrawMs.toFixed(1)} ms mean for all 9 time panels (max ${drag.maxRedrawMs.toFixed(1)} ms)`);
  console.log(`  blank frames     : ${drag.blank} of ${drag.frames}; partial frames: ${drag.partial} of ${drag.frames} (a time panel with no samples, or fewer than the whole run)`);
} finally {
  await browser.close();
  await server.stop();
}
