// Screenshot of a running srem.viser page in headless Chromium (Debian's /usr/bin/chromium, driven
// by playwright-core as e2e.mjs does): waits for viser's canvas and for the scene to arrive, then
// writes the PNG; with STEP, first types it into the Step slider's number box. Run by
// scripts/viser-screenshot: node viser-screenshot.mjs URL OUT.png [STEP]
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const [url, out, step] = process.argv.slice(2);
if (!url || !out) {
  console.error('usage: node viser-screenshot.mjs URL OUT.png');
  process.exit(2);
}
const context = await chromium.launchPersistentContext(mkdtempSync(join(tmpdir(), 'srem-viser-')), {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1500, height: 900 },
  // WebGL in software (SwiftShader), as the browser test draws the workbench's 3D view.
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--no-first-run'],
});
try {
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(url);
  await page.waitForSelector('canvas', { timeout: 30_000 });
  // The side panel's Plan button is sent with the GUI, after the scene nodes.
  await page.getByText('Plan', { exact: true }).first().waitFor({ timeout: 30_000 });
  // SwiftShader's "software WebGL" notice would cover the view.
  const notice = page.locator('#webgl-software-rendering');
  try {
    await notice.waitFor({ timeout: 10_000 });
    await page.waitForTimeout(500); // its entrance transition
    await notice.locator('button').click();
    await notice.waitFor({ state: 'detached', timeout: 5000 });
  } catch {
    // No notice (a GPU), or it went by itself.
  }
  if (step !== undefined) {
    const stepBox = page.locator('xpath=//*[text()="Step"]/ancestor::div[2]//input').last();
    await stepBox.fill(step);
    await stepBox.press('Enter');
  }
  await page.waitForTimeout(4000);
  await page.screenshot({ path: out });
  console.log(`viser-screenshot: wrote ${out}`);
} finally {
  await context.close();
}
