// Opens a report.html in Debian's Chromium as a user would, and fails on anything a user would see
// broken: a console error or uncaught exception, a request that fails, an image that does not decode,
// a video that does not load its first frame, an inline SVG chart whose legend runs out of its box.
// Keeps a full-page screenshot. Usage: node check_report.mjs REPORT_HTML SCREENSHOT_PNG
import { chromium } from "playwright-core";
import { pathToFileURL } from "node:url";

const [report, screenshot] = process.argv.slice(2);
if (!report || !screenshot) {
  console.error("usage: node check_report.mjs REPORT_HTML SCREENSHOT_PNG");
  process.exit(2);
}
const problems = [];
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  // a closed network: no background connections, no component updates
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--autoplay-policy=no-user-gesture-required"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1300, height: 900 } });
  page.on("console", (m) => { if (m.type() === "error") problems.push(`console error: ${m.text()}`); });
  page.on("pageerror", (e) => problems.push(`uncaught exception: ${e.message}`));
  page.on("requestfailed", (r) => {
    // Chromium cancels a media fetch once it has the metadata and asks again by range: ERR_ABORTED on
    // a video is how media loading works, and each video is checked below by decoding a frame
    if (r.resourceType() === "media" && r.failure()?.errorText === "net::ERR_ABORTED") return;
    problems.push(`failed to load ${r.url()}: ${r.failure()?.errorText}`);
  });
  page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()} for ${r.url()}`); });
  await page.goto(pathToFileURL(report).href, { waitUntil: "load" });
  const found = await page.evaluate(async () => {
    const out = { images: 0, videos: 0, charts: 0, broken: [] };
    for (const img of document.images) {
      out.images++;
      if (!img.complete || img.naturalWidth === 0) out.broken.push(`image ${img.src} did not decode`);
    }
    const videos = [...document.querySelectorAll("video")];
    out.videos = videos.length;
    // a video counts as loaded when its metadata arrived and a seek decoded a frame
    await Promise.all(videos.map((v) => new Promise((resolve) => {
      let settled = false;
      const done = (ok, why) => {
        if (settled) return;
        settled = true;
        if (!ok) out.broken.push(`video ${v.currentSrc || v.src}: ${why}`);
        resolve();
      };
      const seek = () => {
        v.addEventListener("seeked", () => done(v.readyState >= 2 && v.videoWidth > 0, "no picture"), { once: true });
        v.currentTime = 0.1;
      };
      v.addEventListener("error", () => done(false, `error ${v.error && v.error.code}`), { once: true });
      setTimeout(() => done(false, "no frame after 30 s"), 30000);
      if (v.error) done(false, `error ${v.error.code}`);
      else if (v.readyState >= 1) seek();
      else v.addEventListener("loadedmetadata", seek, { once: true });
    })));
    for (const svg of document.querySelectorAll("svg")) {
      out.charts++;
      const box = svg.getBoundingClientRect();  // on the page, with every transform applied
      for (const t of svg.querySelectorAll("text")) {
        const b = t.getBoundingClientRect();
        if (b.left < box.left - 1 || b.right > box.right + 1 || b.top < box.top - 1 || b.bottom > box.bottom + 1)
          out.broken.push(`chart text "${t.textContent}" runs out of its ${Math.round(box.width)}-pixel chart`);
      }
    }
    return out;
  });
  problems.push(...found.broken);
  await page.screenshot({ path: screenshot, fullPage: true });
  console.log(`${report}: ${found.charts} charts, ${found.images} images, ${found.videos} videos; ` +
              `screenshot ${screenshot}`);
  if (found.charts === 0) problems.push("the report has no chart");
} finally {
  await browser.close();
}
if (problems.length) {
  for (const p of problems) console.error(p);
  console.error(`${problems.length} problems`);
  process.exit(1);
}
console.log("no console error, every image and video loaded, every chart label inside its chart");
