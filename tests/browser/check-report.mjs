// Loads the HTML report from disk in headless Chromium (Debian's package,
// which .ci/run installs) and fails on
//   - a console error or warning, or an uncaught page error,
//   - a resource that fails to load, or an image that loads but is empty,
//   - a link to a local file that does not exist, or to an anchor the page lacks,
//   - a link outside the report (it must stand alone, offline),
// and keeps a screenshot of the first screen as a test artefact.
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

  fs.mkdirSync(path.dirname(shot), { recursive: true });
  await page.screenshot({ path: shot });
  console.log(`${path.basename(html)}: ${images.length} images, ${hrefs.length} links (${new Set(hrefs).size} distinct), screenshot ${shot}`);
} finally {
  await browser.close();
}
if (problems.length > 0) {
  for (const p of problems) console.error(`FAIL ${p}`);
  process.exit(1);
}
