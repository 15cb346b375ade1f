// Opens an ilslam HTML report in headless Chromium (Debian's /usr/bin/chromium, driven by playwright-core from
// .deps/js) and prints one JSON line: console errors, whether the page finished drawing, how many pixels of the
// 3D canvas differ from its background, each plot's inked pixels, and the open time.
// usage: ILSLAM_JS_DIR=.deps/js/node_modules node check_report.cjs REPORT.html [--screenshot FILE.png] [--width PX]
'use strict';
const path = require('path');

const args = process.argv.slice(2);
const file = args[0];
const shotAt = args.indexOf('--screenshot');
const screenshot = shotAt >= 0 ? args[shotAt + 1] : null;
const widthAt = args.indexOf('--width');
const width = widthAt >= 0 ? Number(args[widthAt + 1]) : 1280;
const { chromium } = require(path.join(process.env.ILSLAM_JS_DIR || '', 'playwright-core'));

(async () => {
  const browser = await chromium.launch({
    executablePath: process.env.ILSLAM_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    // No GPU here: WebGL on Chromium's software renderer (SwiftShader), which must be asked for explicitly.
    args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
      '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width, height: 900 } });
    const consoleErrors = [];
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(String(e)));
    // CPU time of the page's renderer (main thread and whole process): unlike wall time, not inflated when other
    // work shares the machine.
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Performance.enable');
    const t0 = Date.now();
    await page.goto('file://' + path.resolve(file));
    await page.waitForFunction(() => window.ilslamReport && (window.ilslamReport.ready || window.ilslamReport.errors.length > 0),
      null, { timeout: 60000 });
    const loadMs = Date.now() - t0;
    const metrics = Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
    const cpu = { mainThreadMs: Math.round(1000 * metrics.ThreadTime), rendererProcessMs: Math.round(1000 * metrics.ProcessTime),
      scriptMs: Math.round(1000 * metrics.ScriptDuration), compileMs: Math.round(1000 * (metrics.V8CompileDuration || 0)) };
    const result = await page.evaluate(() => {
      const inked = (canvas, isBackground) => {
        const tmp = document.createElement('canvas');
        tmp.width = canvas.width;
        tmp.height = canvas.height;
        const ctx = tmp.getContext('2d');
        ctx.drawImage(canvas, 0, 0);
        const d = ctx.getImageData(0, 0, tmp.width, tmp.height).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && !isBackground(d[i], d[i + 1], d[i + 2])) ++n;
        return { inked: n, pixels: d.length / 4 };
      };
      const r = window.ilslamReport;
      const view = r.canvas3d ? inked(r.canvas3d, (R, G, B) => Math.abs(R - 0x10) + Math.abs(G - 0x15) + Math.abs(B - 0x1a) < 24) : { inked: 0, pixels: 0 };
      // A uPlot chart draws its series on one canvas; white and near-white is background.
      const plots = [...document.querySelectorAll('.uplot')].map((p) => ({
        title: p.querySelector('.u-title') ? p.querySelector('.u-title').textContent : '',
        ...inked(p.querySelector('canvas'), (R, G, B) => R > 235 && G > 235 && B > 235),
      }));
      const views = ['traj-top', 'traj-side'].map((id) => inked(document.getElementById(id), (R, G, B) => R > 235 && G > 235 && B > 235));
      return { ready: r.ready, pageErrors: r.errors, openMs: r.openMs, timings: r.timings, view3d: view, plots, trajectoryViews: views,
        frames: document.querySelectorAll('#gallery img').length };
    });
    if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });
    console.log(JSON.stringify({ ...result, consoleErrors, loadMs, cpu }));
  } finally {
    await browser.close();
  }
})().catch((e) => {
  console.error(String(e && e.stack ? e.stack : e));
  process.exit(2);
});
