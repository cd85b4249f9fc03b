// The README's screenshot (docs/dashboard.png): the dashboard on a job, one speed clicked.
//   node screenshot.mjs CHROMIUM URL JOB_ID SPEED_INDEX OUT.png   (from beside node_modules)
import puppeteer from "puppeteer-core";

const [chromium, url, job, index, out] = process.argv.slice(2);
const browser = await puppeteer.launch({executablePath: chromium, headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  defaultViewport: {width: 1500, height: 1250}});
try {
  const page = await browser.newPage();
  await page.goto(url + "/?job=" + job, {waitUntil: "load"});
  await page.waitForFunction(() => document.getElementById("bifurcation").querySelector("canvas"));
  await page.waitForFunction(() => window.rotordemDashboard.state.complete, {timeout: 60000});
  const at = await page.evaluate((i) => window.rotordemDashboard.speedPosition(i), Number(index));
  await page.mouse.click(at.x, at.y);
  await page.waitForFunction(() => Number(document.getElementById("orbit").dataset.points) > 0, {timeout: 60000});
  await page.mouse.move(at.x, at.y + 40);
  await page.screenshot({path: out});
} finally {
  await browser.close();
}
