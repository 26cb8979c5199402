// Loads the HTML report from disk in headless Chromium (Debian's package,
// which .ci/run installs) and fails on
//   - a console error or warning, or an uncaught page error,
//   - a resource that fails to load, or an image that loads but is empty,
//   - a link to a local file that does not exist, or to an anchor the page lacks,
//   - a link outside the report (it must stand alone, offline),
//   - a page wider than its window at 1280 px and at 390 px, with and without
//     its interactive figures built (it must not scroll sideways),
//   - a literal backtick in the page's text (its Markdown is rendered),
//   - a check counted in no section or in two, Part I over 25 screens,
//     or a filter of the table of all checks that shows the wrong rows,
//   - an interactive figure that does not build, a series of it that puts no
//     pixel on its canvas (the canvas is the same with the series hidden),
//     a series without a name, a logarithmic axis stretched far beyond the
//     data's extent, or a categorical axis whose ticks are not its categories,
//   - at 1280 and 390 px: a first screen without a result, a table or figure
//     wider than its box without a visible cue that it scrolls (or whose
//     first column does not stay in view), figure text displayed under 9 px,
//     a literal "issue #" in the page's text; printed (A4), a table of the
//     outcome or of Part I cut at the page's width,
//   - a figure of mode shapes on the structure that does not move, or that
//     its button does not stop,
//   - an interactive figure whose zoom does not
//     change the time axis of every panel, or whose legend does not hide a
//     series (every figure is built; Fig. 11 is zoomed and toggled),
// and keeps screenshots of the first screen, of every figure, of every
// interactive figure as built and of the zoomed one as test artefacts.
//
// usage: node check-report.mjs REPORT_HTML SCREENSHOT_PNG

import fs from "node:fs";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const [htmlArg, shotArg] = process.argv.slice(2);
if (!htmlArg || !shotArg) {
  console.error("usage: node check-report.mjs REPORT_HTML SCREENSHOT_PNG");
  process.exit(2);
}
const html = path.resolve(htmlArg);
const shot = path.resolve(shotArg);
if (!fs.existsSync(html)) {
  console.error(`${html}: no such file (run \`cargo xtask reproduce\`)`);
  process.exit(2);
}
const executablePath = process.env.CHROMIUM ?? "/usr/bin/chromium";
if (!fs.existsSync(executablePath)) {
  console.error(`${executablePath}: no Chromium (apt-get install chromium, or set CHROMIUM)`);
  process.exit(2);
}

// Without the background-networking flags Chromium keeps trying to reach
// Google's hosts, which this machine's closed network refuses.
const browser = await chromium.launch({
  executablePath,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const problems = [];

// The smallest font of each figure, in its SVG's own units, and the width
// of its viewBox: with the displayed width, the smallest text as displayed.
const svgFonts = {};
for (const f of fs.readdirSync(path.resolve(path.dirname(html), "../figures"))) {
  if (!f.endsWith(".svg")) continue;
  const text = fs.readFileSync(path.resolve(path.dirname(html), "../figures", f), "utf8");
  const vb = /viewBox="0 0 ([0-9.]+) /.exec(text);
  const sizes = [...text.matchAll(/font-size="([0-9.]+)"/g)].map((m) => Number(m[1]));
  if (vb && sizes.length > 0) svgFonts[f] = { min: Math.min(...sizes), width: Number(vb[1]) };
}

// What a reader sees at this width: a result on the first screen, every
// box wider than itself cued, figure text at 9 px at least, no tracker word.
async function readerChecks(page, label) {
  const first = await page.evaluate(() => {
    const lead = document.querySelector(".lead");
    if (!lead) return null;
    const r = lead.getBoundingClientRect();
    return { top: r.top, text: lead.innerText, height: window.innerHeight };
  });
  if (!first) problems.push(`${label}: no result on the first screen (no .lead)`);
  else if (first.top > 0.6 * first.height || !/hold in ours/.test(first.text)) problems.push(`${label}: the first screen's result starts at ${first.top} px of ${first.height}: ${first.text.slice(0, 80)}`);
  const seen = await page.evaluate(() => {
    document.querySelectorAll("details").forEach((d) => (d.open = true));
    rollerCues();
    const out = { uncued: [], unsticky: [], figures: [], tracker: /issue #/i.test(document.body.innerText) };
    for (const el of document.querySelectorAll("table, .figscroll")) {
      if (el.offsetParent === null || el.scrollWidth <= el.clientWidth + 1) continue;
      const cue = el.previousElementSibling;
      if (!cue || !cue.classList.contains("scroll-cue") || cue.offsetParent === null) out.uncued.push(el.id || el.className || el.tagName);
      const td = el.tagName === "TABLE" ? el.querySelector("td") : null;
      if (td && getComputedStyle(td).position !== "sticky") out.unsticky.push(el.className);
    }
    for (const img of document.querySelectorAll(".figscroll img")) {
      if (img.offsetParent !== null) out.figures.push({ src: img.getAttribute("src").split("/").pop(), width: img.clientWidth });
    }
    document.querySelectorAll("details").forEach((d) => (d.open = false));
    return out;
  });
  if (seen.tracker) problems.push(`${label}: the page's text names the tracker ("issue #")`);
  if (seen.uncued.length > 0) problems.push(`${label}: ${seen.uncued.length} boxes scroll sideways without a cue: ${seen.uncued.slice(0, 5).join(", ")}`);
  if (seen.unsticky.length > 0) problems.push(`${label}: ${seen.unsticky.length} scrolling tables lose their first column`);
  let checked = 0;
  for (const f of seen.figures) {
    const font = svgFonts[f.src];
    if (!font) continue;
    checked += 1;
    const shown = (font.min * f.width) / font.width;
    if (shown < 9) problems.push(`${label}: ${f.src} shows its smallest text at ${shown.toFixed(1)} px`);
  }
  if (checked < 20) problems.push(`${label}: only ${checked} figures measured`);
}

try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
  page.on("console", (m) => {
    if (m.type() === "error" || m.type() === "warning") problems.push(`console ${m.type()}: ${m.text()}`);
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("requestfailed", (r) => problems.push(`failed to load ${r.url()}: ${r.failure()?.errorText}`));
  await page.goto(pathToFileURL(html).href, { waitUntil: "load" });

  const images = await page.$$eval("img", (els) => els.map((e) => ({ src: e.getAttribute("src"), ok: e.complete && e.naturalWidth > 0 })));
  for (const i of images) if (!i.ok) problems.push(`image did not load or is empty: ${i.src}`);

  const ids = new Set(await page.$$eval("[id]", (els) => els.map((e) => e.id)));
  const hrefs = await page.$$eval("a[href]", (els) => els.map((e) => e.getAttribute("href")));
  for (const href of new Set(hrefs)) {
    if (/^[a-z][a-z0-9+.-]*:/i.test(href)) {
      problems.push(`link outside the report: ${href}`);
    } else if (href.startsWith("#")) {
      if (!ids.has(decodeURIComponent(href.slice(1)))) problems.push(`broken anchor: ${href}`);
    } else {
      const file = decodeURIComponent(href.split("#")[0]);
      if (!fs.existsSync(path.resolve(path.dirname(html), file))) problems.push(`broken link: ${href}`);
    }
  }

  const widths = await page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, window: window.innerWidth }));
  if (widths.scroll > widths.window) problems.push(`the page scrolls sideways: ${widths.scroll} px wide in a ${widths.window} px window`);
  await readerChecks(page, "1280 px");

  // Each check is counted in exactly one section: the rows of the
  // sections' check tables are the rows of the table of all checks, once
  // each; and every section's count in the Contents is its table's.
  const counted = await page.evaluate(() => {
    const own = [...document.querySelectorAll("details.checks:not(#checks-all) table.checks tr[data-verdict] td:first-child code")].map((e) => e.textContent);
    const all = [...document.querySelectorAll("#checks-all table.checks tr[data-verdict] td:first-child code")].map((e) => e.textContent);
    return { own, all };
  });
  const seen = new Map();
  for (const id of counted.own) seen.set(id, (seen.get(id) || 0) + 1);
  for (const [id, n] of seen) if (n > 1) problems.push(`check ${id} is counted in ${n} sections`);
  for (const id of counted.all) if (!seen.has(id)) problems.push(`check ${id} is counted in no section`);
  if (counted.own.length !== counted.all.length) problems.push(`the sections count ${counted.own.length} checks, the table of all checks ${counted.all.length}`);
  // Part I (the paper, section by section) reads in under 25 screens.
  const part1 = await page.evaluate(() => {
    const y = (id) => document.getElementById(id)?.getBoundingClientRect().top + window.scrollY;
    return { px: y("part-2") - y("part-1"), screen: window.innerHeight };
  });
  if (!Number.isFinite(part1.px)) problems.push("the report has no Part I and Part II (#part-1, #part-2)");
  else if (part1.px > 25 * part1.screen) problems.push(`Part I is ${(part1.px / part1.screen).toFixed(1)} screens long (at most 25)`);
  // The filters of the table of all checks: failing only, then one section.
  const checks = JSON.parse(fs.readFileSync(path.join(path.dirname(html), "checks.json"), "utf8"));
  if (!(await page.$("#checks-all select.filter-verdict"))) {
    problems.push("the table of all checks has no filters");
  } else {
    const visible = () => page.$$eval("#checks-all table.checks tr[data-verdict]", (rows) => rows.filter((r) => !r.hidden).length);
    await page.evaluate(() => { document.getElementById("checks-all").open = true; });
    await page.selectOption("#checks-all select.filter-verdict", "fail");
    const failing = checks.filter((c) => c.verdict === "fail").length;
    if ((await visible()) !== failing) problems.push(`"failing" shows ${await visible()} rows of all checks, not the ${failing} failing`);
    await page.selectOption("#checks-all select.filter-verdict", "");
    await page.selectOption("#checks-all select.filter-section", "table2");
    const inTable2 = await page.$$eval("#checks-table2 table.checks tr[data-verdict]", (r) => r.length);
    if ((await visible()) !== inTable2 || inTable2 === 0) problems.push(`section "table2" shows ${await visible()} rows of all checks, not the section's ${inTable2}`);
    await page.selectOption("#checks-all select.filter-section", "");
    await page.evaluate(() => { document.getElementById("checks-all").open = false; });
  }

  // The text is Markdown rendered (pulldown-cmark): no code span's
  // backticks reach the reader.
  const ticks = await page.evaluate(() => {
    const t = document.body.innerText;
    const out = [];
    for (let i = t.indexOf("`"); i >= 0 && out.length < 5; i = t.indexOf("`", i + 1)) out.push(t.slice(Math.max(0, i - 40), i + 40).replace(/\s+/g, " "));
    return { count: (t.match(/`/g) || []).length, out };
  });
  if (ticks.count > 0) problems.push(`${ticks.count} literal backticks in the page's text, e.g. ${ticks.out.map((o) => JSON.stringify(o)).join("; ")}`);

  fs.mkdirSync(path.dirname(shot), { recursive: true });
  await page.screenshot({ path: shot });

  // Everything folded opened, as a reader who opens it sees it.
  await page.evaluate(() => document.querySelectorAll("details").forEach((d) => { d.open = true; }));
  // A screenshot of every figure as the reader sees it (CI keeps them as
  // artefacts beside the page's): target/browser/figures/<name>.png.
  const names = await page.$$eval("button.interactive", (els) => els.map((e) => e.dataset.figure));
  const figDir = path.join(path.dirname(shot), "figures");
  fs.mkdirSync(figDir, { recursive: true });
  for (const name of names) {
    await page.locator(`figure[id="${name}"] img`).screenshot({ path: path.join(figDir, `${name}.png`) });
  }
  // Every interactive figure builds.
  for (const name of names) {
    await page.click(`button.interactive[data-figure="${name}"]`);
    try {
      await page.waitForFunction((n) => window.ROLLER_CHARTS[n] && window.ROLLER_CHARTS[n].length > 0, name, { timeout: 20000 });
    } catch {
      problems.push(`interactive figure ${name} did not build`);
    }
  }
  // Every series of every interactive figure reaches its canvas: hiding it
  // changes the canvas's pixels. uPlot redraws on the next frame, hence the
  // waits.
  for (const name of names) {
    const found = await page.evaluate(async (n) => {
      const tick = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
      // The canvas's pixels, as a PNG (getImageData on uPlot's context
      // would warn in the console, which this test refuses).
      const hash = (u) => u.ctx.canvas.toDataURL();
      const F = window.ROLLER_FIGURES[n];
      const out = [];
      const charts = window.ROLLER_CHARTS[n];
      for (let p = 0; p < charts.length; p++) {
        const u = charts[p];
        for (let i = 1; i < u.series.length; i++) {
          const label = u.series[i].label;
          if (/^series \d+$/.test(label)) out.push(`panel ${p}: a series without a name (${label})`);
          await tick();
          const shown = hash(u);
          u.setSeries(i, { show: false });
          await tick();
          const hidden = hash(u);
          u.setSeries(i, { show: true });
          await tick();
          if (shown === hidden) out.push(`panel ${p}: "${label}" puts no pixel on the canvas`);
        }
        // A logarithmic axis spans the data, padded, not whole decades.
        for (const [key, coord] of [["x", 0], ["y", 1]]) {
          if (u.scales[key].distr !== 3) continue;
          const vals = u.data.slice(1).flatMap((d) => d[coord]).filter((v) => v > 0);
          const lo = Math.min(...vals), hi = Math.max(...vals);
          const slack = Math.pow(hi / lo, 0.1) * 1.001;
          if (u.scales[key].min < lo / slack || u.scales[key].max > hi * slack) {
            out.push(`panel ${p}: the logarithmic ${key} axis spans ${u.scales[key].min}-${u.scales[key].max} for data in ${lo}-${hi}`);
          }
        }
        const cats = F.y_categories || [];
        if (cats.length > 0) {
          const ticks = (u.axes[1]._values || []).map(String);
          for (const c of cats) if (!ticks.includes(c)) out.push(`panel ${p}: the categorical y axis lacks the tick "${c}" (has ${ticks.join(", ")})`);
        }
      }
      return out;
    }, name);
    for (const f of found) problems.push(`interactive figure ${name}, ${f}`);
    // Its screenshot, as built: target/browser/interactive/<name>.png.
    const chartDir = path.join(path.dirname(shot), "interactive");
    fs.mkdirSync(chartDir, { recursive: true });
    await page.locator(`#chart-${name}`).screenshot({ path: path.join(chartDir, `${name}.png`) });
  }
  // The mode shapes on the structure move: their canvas changes from one
  // moment to the next, and stands still once its button stops it.
  const moving = await page.evaluate(() => Object.keys(window.ROLLER_FIGURES).filter((n) => window.ROLLER_FIGURES[n].series.some((s) => s.motion && s.motion.length)));
  if (!moving.includes("table1-shapes")) problems.push(`the mode shapes on the structure do not move: moving figures ${JSON.stringify(moving)}`);
  for (const name of moving) {
    const result = await page.evaluate(async (n) => {
      const wait = (ms) => new Promise((r) => setTimeout(r, ms));
      const u = window.ROLLER_CHARTS[n][0];
      const a = u.ctx.canvas.toDataURL();
      await wait(400);
      const b = u.ctx.canvas.toDataURL();
      const button = u.root.nextElementSibling;
      if (!button || !button.classList.contains("animation")) return "no button to stop its animation";
      button.click();
      await wait(100);
      const c = u.ctx.canvas.toDataURL();
      await wait(400);
      const d = u.ctx.canvas.toDataURL();
      if (a === b) return "its canvas did not change in 0.4 s";
      if (c !== d) return "its canvas still changes after the button stopped it";
      return "";
    }, name);
    if (result) problems.push(`animated figure ${name}: ${result}`);
  }
  // Zoom and legend on Fig. 11 (stacked time histories).
  const fig = "fig11-isolated-free-vibration";
  if (names.includes(fig)) {
    const range = () => page.evaluate((n) => window.ROLLER_CHARTS[n].map((u) => [u.scales.x.min, u.scales.x.max]), fig);
    const before = await range();
    const over = await page.$(`#chart-${fig} .u-over`);
    await over.scrollIntoViewIfNeeded();
    const box = await over.boundingBox();
    await page.mouse.move(box.x + 0.3 * box.width, box.y + 0.5 * box.height);
    await page.mouse.down();
    await page.mouse.move(box.x + 0.45 * box.width, box.y + 0.5 * box.height, { steps: 8 });
    await page.mouse.up();
    const after = await range();
    const zoomed = after.every(([a, b], i) => b - a < 0.5 * (before[i][1] - before[i][0]));
    const synced = after.every(([a, b]) => Math.abs(a - after[0][0]) < 1e-9 && Math.abs(b - after[0][1]) < 1e-9);
    if (!zoomed) problems.push(`zooming ${fig} did not narrow its time axes: ${JSON.stringify(before)} -> ${JSON.stringify(after)}`);
    if (!synced) problems.push(`the panels of ${fig} do not share the zoomed time axis: ${JSON.stringify(after)}`);
    const labels = await page.$$eval(`#chart-${fig} .u-legend .u-series .u-label`, (els) => els.map((e) => e.textContent));
    if (!labels.some((l) => l.includes("EMULATED"))) problems.push(`the interactive ${fig} does not label its emulated recording: ${labels}`);
    // The first legend entry is the first series (uPlot's x series has none).
    await page.click(`#chart-${fig} .u-legend .u-series:nth-child(1)`);
    const shown = await page.evaluate((n) => window.ROLLER_CHARTS[n][0].series[1].show, fig);
    if (shown !== false) problems.push(`a legend click on ${fig} did not hide its series`);
    const kept = await range();
    if (Math.abs(kept[0][0] - after[0][0]) > 1e-9 || Math.abs(kept[0][1] - after[0][1]) > 1e-9) {
      problems.push(`hiding a series of ${fig} lost the zoom: ${JSON.stringify(after[0])} -> ${JSON.stringify(kept[0])}`);
    }
    await page.screenshot({ path: shot.replace(/\.png$/, "-interactive.png"), clip: { x: 0, y: Math.max(0, box.y - 60), width: 1280, height: 700 } });
  } else {
    problems.push(`no interactive ${fig} in the report`);
  }
  const after2 = await page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, window: window.innerWidth }));
  if (after2.scroll > after2.window) problems.push(`with the interactive figures the page scrolls sideways: ${after2.scroll} px`);
  // A phone's width: nothing scrolls sideways, with every interactive
  // figure built too (tables scroll inside their own box).
  const narrow = await browser.newPage({ viewport: { width: 390, height: 844 } });
  narrow.on("pageerror", (e) => problems.push(`page error at 390 px: ${e.message}`));
  await narrow.goto(pathToFileURL(html).href, { waitUntil: "load" });
  const wide = () => narrow.evaluate(() => document.documentElement.scrollWidth);
  const w390 = await wide();
  if (w390 > 390) problems.push(`at 390 px the page scrolls sideways: ${w390} px wide`);
  await narrow.screenshot({ path: shot.replace(/\.png$/, "-390.png") });
  await readerChecks(narrow, "390 px");
  // Printed on A4: the outcome and Part I, no table cut at the page's width.
  const print = await browser.newPage({ viewport: { width: 794, height: 1123 } });
  await print.goto(pathToFileURL(html).href, { waitUntil: "load" });
  await print.emulateMedia({ media: "print" });
  const cut = await print.evaluate(() =>
    [...document.querySelectorAll("table")]
      .filter((t) => t.offsetParent !== null && t.getBoundingClientRect().right > document.documentElement.clientWidth + 1)
      .map((t) => {
        let p = t.previousElementSibling;
        while (p && p.classList.contains("scroll-cue")) p = p.previousElementSibling;
        return `${t.className} after "${(p?.innerText || "").slice(0, 60)}" (${Math.round(t.getBoundingClientRect().right)} px)`;
      }),
  );
  if (cut.length > 0) problems.push(`printed: ${cut.length} tables wider than the page: ${cut.slice(0, 5).join(", ")}`);
  await print.pdf({ path: shot.replace(/\.png$/, ".pdf"), format: "A4", printBackground: true });
  await narrow.evaluate(() => document.querySelectorAll("button.interactive").forEach((b) => b.click()));
  try {
    await narrow.waitForFunction((ns) => ns.every((n) => window.ROLLER_CHARTS[n] && window.ROLLER_CHARTS[n].length > 0), names, { timeout: 60000 });
  } catch {
    problems.push(`at 390 px not every interactive figure built`);
  }
  const w390charts = await wide();
  if (w390charts > 390) problems.push(`at 390 px with the interactive figures built the page scrolls sideways: ${w390charts} px wide`);
  console.log(`${path.basename(html)}: ${images.length} images, ${hrefs.length} links (${new Set(hrefs).size} distinct), screenshot ${shot}`);
} finally {
  await browser.close();
}
if (problems.length > 0) {
  for (const p of problems) console.error(`FAIL ${p}`);
  process.exit(1);
}
