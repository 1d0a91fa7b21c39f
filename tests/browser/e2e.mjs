// End-to-end test of the workbench in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core): load the page, type an instruction, see its parse tree, plan, scrub the
// replay, see the actions and verdicts, accept exactly the plan's goal, drag a reference box and see
// the landscape change, teach a concept, and watch a long plan's iterations live; then execute a
// plan in the simulator with the 3D view open (WebGL through SwiftShader), check the badges and
// Accept executed scene, and check that a page without WebGL still plans and executes; then
// words.mjs's steps (the landscape's object, the status line, errors in words, typo fixes, Save
// and the icon). Saves screenshots.
//
// SREM_URL names the running `srem serve` (scripts/browser-test starts one); SCREENSHOT_DIR
// (default docs/screenshots) receives the PNGs. Without Chromium, outside CI, it says it was
// skipped and why, and exits 0.

import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as words from './words.mjs';
import { onePlanPerRunStep, responsivenessStep, replaySpeedStep } from './runs.mjs';
import { perceivedSceneStep } from './perceived.mjs';
import { planTermsStep } from './plan-terms.mjs';
import { armRosHomeStep, armTruthSteps } from './arm.mjs';

const CHROMIUM = '/usr/bin/chromium';
const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '..', '..');
const url = process.env.SREM_URL;
const shots = resolve(process.env.SCREENSHOT_DIR ?? join(root, 'docs', 'screenshots'));
const instruction = process.env.SREM_INSTRUCTION ?? 'put the red cube left of the blue bowl and behind the green ring';

function skip(reason) {
  if (process.env.CI) {
    console.error(`browser test: FAILED: ${reason} (in CI this must run)`);
    process.exit(1);
  }
  console.log(`browser test: skipped: ${reason}`);
  process.exit(0);
}

if (!url) skip('SREM_URL is not set; run scripts/browser-test, which starts srem serve');
if (!existsSync(CHROMIUM)) skip(`${CHROMIUM} is not installed (apt-get install chromium)`);
let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch {
  skip('playwright-core is not installed (npm ci in tests/browser)');
}

function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
  console.log(`ok - ${message}`);
}

// Teach mode: three examples of a new relation from random layouts, roles marked by clicking the
// boxes, a short training with live progress, the concept's samples and landscape, its words in
// the instruction box, and its removal. It trains into the server's library folder, so it runs
// only when that is not the repository's own scenes/concepts.
async function teachStep(page, nObjects) {
  const library = await page.evaluate(() => window.srem.teach.model.info?.library ?? null);
  if (!library || resolve(library) === resolve(root, 'scenes', 'concepts')) {
    console.log(`ok - teach step skipped: the server's library is ${library ?? 'not writable'}; start it with --library TMPDIR`);
    return;
  }
  await page.click('#teach-toggle');
  check(await page.isVisible('#teach-panel'), 'the Teach button opens the Teach panel');
  await page.fill('#teach-name', 'near_test');
  await page.selectOption('#teach-kind', 'relation');
  await page.fill('#teach-words', 'near test, close beside');
  const clickObject = async (id) => {
    // The table may be redrawing (a role tool was just picked): measure the box once it is there.
    const rect = page.locator(`#table g.obj[data-id="${id}"] rect`).first();
    let box = null;
    for (let tries = 0; !box && tries < 40; tries++) {
      box = await rect.boundingBox();
      if (!box) await page.waitForTimeout(50);
    }
    check(box !== null, `${id} is drawn on the table`);
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  };
  for (let k = 1; k <= 3; k++) {
    // A new example opens on the table with the Subject tool active.
    await page.click('#teach-new-random');
    await page.waitForFunction((n) => Number(document.body.dataset.teachExamples) === n, k);
    await page.waitForSelector('#teach-role-subject[aria-pressed="true"]');
    await clickObject('o1');
    await page.click('#teach-role-reference');
    await clickObject('o2');
    await page.waitForSelector('#table .role-reference');
  }
  check((await page.locator('#teach-examples .example').count()) === 3, 'three examples in the strip');
  check((await page.locator('#table .role-subject').count()) === 1, 'the open example shows its roles on the table');
  check((await page.locator('#teach-errors li').count()) === 0, 'the example set passes the checks');
  await page.fill('#teach-steps', '60');
  await page.click('#teach-train');
  await page.waitForFunction(() => Number(document.getElementById('teach-progress').value) > 0, null, { timeout: 120000 });
  const running = (await page.getAttribute('body', 'data-train')) === 'running';
  check(!running || !(await page.isDisabled('#teach-cancel')), 'training shows a progress bar and can be cancelled while it runs');
  await page.waitForSelector('body[data-train="done"]', { timeout: 600000 });
  check((await page.locator('#teach-samples canvas').count()) > 0, 'samples drawn during training are shown as small tables');
  const row = '#teach-concepts li[data-concept="near_test"]';
  check((await page.textContent(row)).includes('trained'), 'the trained concept is in the library list');
  await page.waitForFunction(() => Number(document.body.dataset.teachGallery ?? 0) > 0, null, { timeout: 60000 });
  check((await page.locator('#teach-gallery .badge').count()) > 0, 'a gallery of samples with verdicts');
  await page.click('#teach-examples .example[data-example="0"]');
  const before = Number(await page.getAttribute('body', 'data-landscapes'));
  await page.click(`${row} [data-action="landscape"]`);
  await page.waitForFunction((n) => Number(document.body.dataset.landscapes) > n, before, { timeout: 60000 });
  await page.waitForSelector('#table #landscape-image');
  check(true, "the concept's landscape lies under the example's boxes");
  await page.screenshot({ path: join(shots, 'teach.png') });
  await page.click('#teach-back');
  const restored = await page
    .waitForFunction((n) => document.querySelectorAll('#table g.obj').length === n, nObjects, { timeout: 10000 })
    .then(() => true, () => false);
  check(restored, 'Back to scene restores the tab scene');
  await page.fill('#instruction', 'put the red cube close beside the blue bowl');
  await page.waitForFunction(() => [...document.querySelectorAll('#parse-tree .concept')].some((e) => e.textContent === 'near_test'), null, { timeout: 10000 });
  check(true, 'the new words parse in the instruction box at once');
  page.once('dialog', (dialog) => dialog.accept());
  await page.click(`${row} [data-action="remove"]`);
  await page.waitForSelector(row, { state: 'detached', timeout: 30000 });
  check(true, 'the concept can be removed again');
  await page.click('#teach-toggle');
  check(!(await page.isVisible('#teach-panel')), 'the Teach button closes the panel');
}

// The plan's outcome as the page shows it: the action list and the badges at the goal are the plan's.
async function checkActionsAndVerdicts(page) {
  const result = await page.evaluate(() => window.srem.state.plan.result);
  const picks = await page.$$eval('#actions li', (lis) => lis.map((li) => li.dataset.pick));
  check(picks.length === result.actions.length && picks.every((p, k) => p === result.actions[k].pick), `the action list shows the plan's ${picks.length} pick-and-place actions in order`);
  check((await page.textContent('#plan-moved')).includes(result.moved.join(', ') || 'nothing'), `the page says what moved (${result.moved.join(', ') || 'nothing'})`);
  check((await page.textContent('#step-label')).includes('goal'), 'at the end the table shows the settled goal');
  const badges = await page.$$eval('#legend .badge', (bs) => bs.map((b) => b.textContent));
  const expected = result.terms.map((t) => (t.satisfied ? 'satisfied' : 'violated'));
  check(JSON.stringify(badges) === JSON.stringify(expected), `the badges are the plan's verdicts (${badges.join(', ')})`);
}

// Accepts the shown plan and checks the scene against `plan.goal`, object by object.
async function acceptAndCheck(page) {
  const { result, before } = await page.evaluate(() => ({
    result: window.srem.state.plan.result,
    before: window.srem.state.history.present.objects.map((o) => ({ id: o.id, position: o.position })),
  }));
  const nChains = result.chains.length;
  if (nChains > 1) {
    const other = (result.best_chain + 1) % nChains;
    await page.click(`#chains .chain[data-chain="${other}"]`);
    check(await page.isDisabled('#accept'), 'Accept is off while another chain than the plan\'s is shown');
    await page.click(`#chains .chain[data-chain="${result.best_chain}"]`);
  }
  check(!(await page.isDisabled('#accept')), 'Accept is on for the plan\'s goal');
  await page.click('#accept');
  const after = await page.evaluate(() => window.srem.state.history.present.objects.map((o) => ({ id: o.id, position: o.position })));
  const goal = new Map(result.goal.objects.map((o) => [o.id, o.position]));
  const wrong = after.filter((o) => !goal.has(o.id) || o.position[0] !== goal.get(o.id)[0] || o.position[1] !== goal.get(o.id)[1]);
  check(after.length === goal.size && wrong.length === 0, `every object ends at plan.goal's position${wrong.length ? ` (not ${wrong.map((o) => o.id).join(', ')})` : ''}`);
  const stayed = before.filter((o) => !result.moved.includes(o.id));
  const drifted = stayed.filter((o) => {
    const now = after.find((a) => a.id === o.id).position;
    return now.some((v, k) => v !== o.position[k]);
  });
  check(stayed.length > 0 && drifted.length === 0, `the ${stayed.length} objects the plan did not move stay where they were`);
  return result;
}

// A long plan (a circle of 7 at 400 steps × 16 chains): its iterations arrive while the sampler
// runs and the table follows them; then Accept puts every cube where the plan says.
async function livePlanStep(page) {
  const cube = (i, x, y) => ({ id: `c${i}`, category: 'cube', color: 'red', size: [0.04, 0.04, 0.04], position: [x, y, 0.02], yaw: 0 });
  const objects = [[0.3, -0.4], [0.35, -0.3], [0.7, -0.35], [0.3, 0.1], [0.65, 0.05], [0.4, 0.4], [0.7, 0.42]].map(([x, y], i) => cube(i + 1, x, y));
  objects.push({ id: 'bowl', category: 'bowl', color: 'blue', size: [0.12, 0.12, 0.06], position: [0.5, -0.2, 0.03], yaw: 0 });
  const scene = { version: 1, workspace: { x: [0.25, 0.75], y: [-0.5, 0.5] }, objects };
  await page.setInputFiles('#scene-upload', { name: 'circle7.scene.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scene)) });
  await page.waitForFunction(() => document.querySelectorAll('#table g.obj').length === 8, null, { timeout: 10000 });
  await page.fill('#set-steps', '400');
  await page.fill('#set-chains', '16');
  await page.fill('#instruction', 'rearrange red cubes into a circle');
  await page.waitForFunction(() => [...document.querySelectorAll('#parse-tree .concept')].some((e) => e.textContent === 'circle'), null, { timeout: 10000 });
  // Where the boxes are on screen (live frames slide the drawn boxes rather than draw them again).
  const drawn = () => page.$$eval('#table g.obj[data-id^="c"] rect', (rs) => rs.map((r) => { const b = r.getBoundingClientRect(); return `${b.x.toFixed(1)},${b.y.toFixed(1)}`; }).join(' '));
  const startDrawn = await drawn();
  await page.click('#plan');
  await page.waitForFunction(() => Number(document.body.dataset.liveFrames ?? 0) >= 2 && document.body.dataset.plan === 'running', null, { timeout: 60000 });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const firstLive = { n: Number(await page.getAttribute('body', 'data-live-frames')), label: await page.textContent('#step-label'), drawn: await drawn(), running: (await page.getAttribute('body', 'data-plan')) === 'running' };
  check(firstLive.running && firstLive.label.startsWith('live:'), `frames arrive before the plan ends (${firstLive.n} so far; "${firstLive.label}")`);
  check(firstLive.drawn !== startDrawn, 'the table shows the live iterations while the sampler runs');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 300000 });
  const nLive = Number(await page.getAttribute('body', 'data-live-frames'));
  const nFrames = Number(await page.getAttribute('#scrub', 'max')) + 1;
  check(nLive >= 2 && nFrames >= 400, `then the full trajectory: ${nFrames} frames to scrub after ${nLive} live ones`);
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 30000 });
  await page.screenshot({ path: join(shots, 'live.png') });
  await checkActionsAndVerdicts(page);
  const result = await acceptAndCheck(page);
  check(!result.moved.includes('bowl'), 'the bowl, not a member, is not moved');
}

/** Plans the instruction on a fresh page's default scene (Enter) and waits for the plan. */
async function planOnDefaultScene(page, steps = null, at = url) {
  await page.goto(at);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });
  if (steps) await page.fill('#set-steps', String(steps));
  await page.fill('#instruction', instruction);
  await page.waitForSelector('#parse-tree li .concept', { timeout: 10000 });
  check(await page.isDisabled('#execute'), 'Execute is off before a plan exists');
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 30000 });
}

// Execute in the simulator, closed loop at 1×, the 3D view open: frames stream, the table and the
// 3D view follow, a badge per action as the server reports it, then Accept executed scene.
async function executeStep(page) {
  await planOnDefaultScene(page);
  check(!(await page.isDisabled('#execute')), 'Execute is on once the plan is done');
  await page.selectOption('#exec-loop', 'closed');
  await page.selectOption('#exec-speed', '1');
  const before = await page.evaluate(() => window.srem.state.history.present);
  await page.click('#execute');
  await page.waitForSelector('body[data-execution="running"]', { timeout: 10000 });
  await page.waitForFunction(() => document.body.dataset.view3d, null, { timeout: 30000 });
  const view3d = await page.getAttribute('body', 'data-view3d');
  const why = view3d === 'off' ? await page.textContent('#view3d-off') : '';
  check(view3d === 'on', `the 3D view opens with WebGL (SwiftShader)${why ? `: ${why}` : ''}`);
  await page.waitForFunction(() => Number(document.body.dataset.simFrames ?? 0) >= 45, null, { timeout: 60000 });
  // Frames drawn per second over two seconds of the running execution.
  const fps = await page.evaluate(async () => {
    const v = window.srem.state.view3d;
    const d0 = v.stats().drawn;
    const t0 = performance.now();
    await new Promise((r) => setTimeout(r, 2000));
    return ((v.stats().drawn - d0) * 1000) / (performance.now() - t0);
  });
  const stillRunning = (await page.getAttribute('body', 'data-execution')) === 'running';
  console.log(`# 3D view: ${fps.toFixed(1)} frames drawn per second during the execution${stillRunning ? '' : ' (it ended within the window)'}`);
  check(fps > 0, 'the 3D view draws while the arm moves');
  const moving = await page.evaluate(() => {
    const f = window.srem.state.execution.frames;
    return JSON.stringify(f[0].links) !== JSON.stringify(f[f.length - 1].links);
  });
  check(moving, 'the arm\'s links move from frame to frame');
  await page.screenshot({ path: join(shots, 'execute.png') });
  await page.waitForSelector('body[data-execution="done"]', { timeout: 300000 });
  const { reports, streamed, terms, nTerms } = await page.evaluate(() => {
    const ex = window.srem.state.execution;
    return { reports: ex.result.actions, streamed: ex.badges, terms: ex.terms, nTerms: window.srem.state.plan.result.terms.length };
  });
  const badges = await page.$$eval('#exec-badges .exec-badge', (els) => els.map((e) => `${e.dataset.index}:${e.dataset.pick}:${e.dataset.outcome}`));
  const expected = reports.map((r) => `${r.index}:${r.pick}:${r.outcome}`);
  check(reports.length > 0 && JSON.stringify(badges) === JSON.stringify(expected), `one badge per action, as the server reported them (${badges.join(', ')})`);
  check(JSON.stringify(streamed) === JSON.stringify(reports), 'the badges came as each action ended, the same reports as the final one');
  check(terms.length === nTerms && (await page.locator('#exec-terms li').count()) === nTerms, `each of the ${nTerms} terms is judged on the executed scene (${terms.map((t) => (t.holds ? 'holds' : 'broken')).join(', ')})`);
  const goalShown = await page.waitForFunction(() => document.querySelectorAll('#table .exec-goal').length > 0, null, { timeout: 10000 }).then(() => true, () => false);
  check(goalShown, 'the table shows the goal beside the executed poses');
  await page.screenshot({ path: join(shots, 'executed.png') });
  const executed = await page.evaluate(() => window.srem.state.execution.result.scene.objects);
  await page.click('#accept-executed');
  const after = await page.evaluate(() => window.srem.state.history.present.objects);
  const at = new Map(executed.map((o) => [o.id, o]));
  const wrong = after.filter((o) => !at.has(o.id) || o.position.some((v, k) => v !== at.get(o.id).position[k]) || o.yaw !== at.get(o.id).yaw);
  check(after.length === executed.length && wrong.length === 0, `Accept executed scene puts each object at its executed pose${wrong.length ? ` (not ${wrong.map((o) => o.id).join(', ')})` : ''}`);
  await page.click('#table', { position: { x: 5, y: 5 } });
  await page.keyboard.press('Control+z');
  const undone = await page.evaluate(() => window.srem.state.history.present);
  check(JSON.stringify(undone.objects) === JSON.stringify(before.objects), 'Ctrl+Z undoes it');
}

// The camera panel: the heightmap and the D415 above the table, rendered and perceived, the boxes on
// the images; then the perceived scene replaces the tab's, to plan on.
async function cameraStep(page) {
  const nObjects = await page.evaluate(() => window.srem.state.history.present.objects.length);
  for (const camera of ['top', 'heightmap']) {
    await page.selectOption('#look-camera', camera);
    await page.click('#look');
    await page.waitForFunction(() => !document.getElementById('look').disabled && !document.getElementById('camera-images').hidden, null, { timeout: 60000 });
    await page.waitForFunction(() => document.getElementById('camera-rgb').complete && document.getElementById('camera-rgb').naturalWidth > 0, null, { timeout: 10000 });
    const seen = await page.locator('#camera-boxes polygon').count();
    check(seen > 0 && seen <= nObjects + 1, `the ${camera} camera's image shows ${seen} perceived boxes (${nObjects} objects on the table)`);
  }
  await page.locator('#camera-panel').screenshot({ path: join(shots, 'camera.png') });
  await perceivedSceneStep(page, check);
}

// The Arm panel against a fake arm: preview (exactly what each step sends, the path on the
// table, nothing moves), arm once the cell is confirmed clear, one step, stop. scripts/browser-test
// starts `srem serve --arm fake` (the fake UR controller: URScript) at SREM_URL and `srem serve
// --arm fake-ros:fr3` (the fake rosbridge with scripted MoveIt: trajectories and Franka Hand
// goals) at SREM_ROS_URL.
async function armStep(page, { at = url, sends, what, shot }) {
  await planOnDefaultScene(page, null, at);
  if (!(await page.isVisible('#arm-panel'))) {
    check(!process.env.CI, `the server at ${at} drives no arm (start it with --arm fake); the Arm step is skipped`);
    return;
  }
  await page.click('#arm-checks');
  await page.waitForFunction(() => document.querySelectorAll('#arm-check-list li').length > 0, null, { timeout: 20000 });
  await page.click('#arm-preview');
  await page.waitForSelector('body[data-arm="previewed"]', { timeout: 60000 });
  const scripts = await page.textContent('#arm-script-text');
  check(sends.every((s) => scripts.includes(s)), `Preview shows ${what}`);
  await page.waitForFunction(() => document.querySelectorAll('#table .arm-path').length === 1, null, { timeout: 10000 });
  check(true, 'the tool path is drawn on the table');
  check(await page.isDisabled('#arm-enable'), 'Arm stays off until the cell is confirmed clear');
  await page.check('#arm-cell-clear');
  await page.click('#arm-enable');
  await page.waitForSelector('body[data-arm="armed"]', { timeout: 30000 });
  check(!(await page.isDisabled('#arm-step')) && (await page.isDisabled('#arm-run-all')), 'armed: Step is on, Run all needs its own confirmation');
  await page.click('#arm-step');
  await page.waitForSelector('body[data-arm="ran"]', { timeout: 120000 });
  const status = await page.textContent('#status');
  check(status.includes('ran step 1'), `one step ran on the fake arm ("${status}")`);
  check(!(await page.isDisabled('#arm-accept')), 'the fake\'s table can be accepted into the editor');
  await page.click('#arm-stop');
  await page.waitForSelector('body[data-arm="stopped"]', { timeout: 20000 });
  check(true, 'Stop answers');
  await calibrationStep(page);
  await page.locator('#arm-panel').screenshot({ path: join(shots, shot) });
}

// Calibration by touching the marked points: the fake's tool is jogged onto each (a hand moves a
// real arm's), Touch reads it, and Save puts the fit in force.
async function calibrationStep(page) {
  await page.click('#arm-calibration summary');
  await page.waitForFunction(() => document.querySelectorAll('#arm-calib-table tbody tr').length >= 3, null, { timeout: 20000 });
  check(await page.isDisabled('#arm-calib-save'), 'Save calibration is off until three points fit');
  const rows = await page.locator('#arm-calib-table tbody tr').count();
  const answered = async (click) => {
    const n = await page.getAttribute('body', 'data-arm-calib');
    await click();
    await page.waitForFunction((m) => document.body.dataset.armCalib !== m, n, { timeout: 10000 });
  };
  for (let i = 0; i < rows; i += 1) {
    await answered(() => page.locator('#arm-calib-table tbody tr').nth(i).locator('button', { hasText: 'Jog here' }).click());
    await answered(() => page.locator('#arm-calib-table tbody tr').nth(i).locator('button.arm-touch').click());
  }
  const fit = await page.textContent('#arm-calib-fit');
  check(fit.includes(`${rows} of ${rows} points touched`) && fit.includes('· good'), `every marked point touched and the fit good ("${fit}")`);
  await page.click('#arm-calib-save');
  await page.waitForSelector('body[data-arm="calibrated"]', { timeout: 10000 });
  check((await page.textContent('#arm-calib-fit')).includes('in memory'), 'Save puts the fit in force (a fake keeps it in memory)');
}

async function rosArmStep(context) {
  const rosUrl = process.env.SREM_ROS_URL;
  if (!rosUrl) {
    check(!process.env.CI, 'SREM_ROS_URL is not set (scripts/browser-test sets it); the ROS 2 Arm step is skipped');
    return;
  }
  const page = await context.newPage();
  await armStep(page, {
    at: rosUrl,
    sends: ['/execute_trajectory', 'franka_gripper/grasp'],
    what: 'the exact MoveIt trajectories and Franka Hand goals',
    shot: 'arm-ros.png',
  });
  check((await page.textContent('#arm-kind')).includes('rosbridge'), 'the panel says it drives the fake rosbridge');
  await armRosHomeStep(page, { check });
  await page.close();
}

// Without WebGL the 3D view says why it is off, and planning and executing still work (E key).
async function noWebglStep(context) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (err) => errors.push(err.message));
  await page.addInitScript(() => {
    const getContext = HTMLCanvasElement.prototype.getContext;
    HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
      return String(kind).startsWith('webgl') ? null : getContext.call(this, kind, ...rest);
    };
  });
  await planOnDefaultScene(page, 60);
  await page.click('#view3d-toggle');
  await page.waitForSelector('body[data-view3d="off"]', { timeout: 30000 });
  check((await page.textContent('#view3d-off')).includes('WebGL'), `without WebGL the 3D view says why it is off: "${await page.textContent('#view3d-off')}"`);
  await page.selectOption('#exec-speed', '8');
  await page.click('#table', { position: { x: 5, y: 5 } });
  await page.keyboard.press('e');
  await page.waitForSelector('body[data-execution="running"]', { timeout: 10000 });
  await page.waitForSelector('body[data-execution="done"]', { timeout: 300000 });
  check((await page.locator('#exec-badges .exec-badge').count()) > 0, 'without WebGL, E still executes and the badges come');
  check(errors.length === 0, `no errors in the page without WebGL${errors.length ? `: ${errors.join('; ')}` : ''}`);
  await page.close();
}

mkdirSync(shots, { recursive: true });
const profile = mkdtempSync(join(tmpdir(), 'srem-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM,
  headless: true,
  acceptDownloads: true,
  viewport: { width: 1500, height: 900 },
  args: [
    '--headless',
    '--no-sandbox',
    '--disable-gpu',
    // WebGL in software (SwiftShader) for the 3D view; the page itself composites in software.
    '--enable-unsafe-swiftshader',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
  ],
});
let failed = false;
try {
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on('pageerror', (err) => pageErrors.push(err.message));
  await page.goto(url);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });
  const nObjects = await page.locator('#table g.obj').count();
  check(nObjects > 0, `the table shows the default scene's ${nObjects} objects`);
  await page.locator('#table-panel').screenshot({ path: join(shots, 'table.png') });

  // An instruction the parser cannot read is underlined where it fails.
  await page.fill('#instruction', 'put the red cube zorgle the blue bowl');
  await page.waitForSelector('#instruction-echo .err', { timeout: 10000 });
  check((await page.textContent('#parse-error')).length > 0, 'an unreadable instruction is underlined and explained');

  await page.fill('#instruction', instruction);
  await page.waitForSelector('#parse-tree li .concept', { timeout: 10000 });
  const concepts = await page.locator('#parse-tree > li .concept').allTextContents();
  check(concepts.length >= 2, `the parse tree shows the predicates: ${concepts.join(', ')}`);
  check((await page.locator('#table [class^="role-"]').count()) > 0, 'grounded objects are highlighted on the table');
  await page.hover('#parse-tree > li:first-child ul li:first-child .node');
  await page.locator('#instruction-panel').screenshot({ path: join(shots, 'instruction.png') });

  // Plan with Enter; frames stream and the replay plays.
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 20000 });
  const nFrames = Number(await page.getAttribute('#scrub', 'max')) + 1;
  check(nFrames > 2, `the plan streamed ${nFrames} frames`);
  const subject = 'g.obj[data-id]';
  const positionAt = async (k) => {
    await page.$eval('#scrub', (el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, k);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    return page.$$eval(subject, (gs) => gs.map((g) => g.querySelector('rect').getAttribute('x') + ',' + g.querySelector('rect').getAttribute('y')).join(' '));
  };
  const start = await positionAt(0);
  const end = await positionAt(nFrames - 1);
  check(start !== end, 'scrubbing from the first to the last iteration moves the objects');
  const mid = Math.floor(nFrames / 3);
  await positionAt(mid);
  check((await page.textContent('#step-label')).includes(`${mid} /`), `the scrub slider shows iteration ${mid}`);
  check((await page.locator('#table .ghost').count()) > 0, 'ghosts mark the start positions');
  check((await page.locator('#legend .badge').count()) > 0, 'each term has a satisfied/violated badge');
  check((await page.locator('#chains .chain').count()) > 0, 'the chains end layouts are shown as thumbnails');
  await page.waitForFunction(() => Number(document.body.dataset.landscapes ?? 0) > 0, null, { timeout: 30000 });
  await page.locator('#plan-panel').screenshot({ path: join(shots, 'plan.png') });
  // The whole page mid-replay: the table with its landscape, the parse tree, the plan.
  await page.screenshot({ path: join(shots, 'workbench.png') });

  // The plan as a Rerun recording, downloaded.
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 120000 }), page.click('#record')]);
  const rrd = await download.path();
  check(download.suggestedFilename().endsWith('.rrd') && readFileSync(rrd).subarray(0, 4).toString() === 'RRF2', `Record .rrd downloads a Rerun recording (${download.suggestedFilename()})`);

  // Accept the goal (undoable): every object ends exactly at plan.goal, an object the plan did not
  // move stays where it was. Then drag a reference box: the landscape follows.
  await positionAt(nFrames - 1);
  await checkActionsAndVerdicts(page);
  await acceptAndCheck(page);
  // The table redraws on the next animation frame; wait for it rather than race it.
  const noGhosts = await page
    .waitForFunction(() => document.querySelectorAll('#table .ghost').length === 0, null, { timeout: 10000 })
    .then(() => true, () => false);
  check(noGhosts, 'accepting ends the replay');
  const reference = await page.$eval('#ls-object', () => {
    const s = window.srem.state;
    const terms = s.parsed?.terms ?? [];
    return terms.find((t) => t.references?.length)?.references[0] ?? null;
  });
  check(reference !== null, `the goal has a reference object (${reference})`);
  await page.waitForFunction(() => Number(document.body.dataset.landscapes ?? 0) > 0, null, { timeout: 30000 });
  await page.waitForTimeout(500);
  const sumBefore = await page.getAttribute('body', 'data-landscape-sum');
  const countBefore = Number(await page.getAttribute('body', 'data-landscapes'));
  const box = await page.locator(`#table g.obj[data-id="${reference}"] rect`).first().boundingBox();
  const from = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(from[0] + 12 * k, from[1] + 6 * k);
  await page.mouse.up();
  await page.waitForFunction((n) => Number(document.body.dataset.landscapes) > n, countBefore, { timeout: 30000 });
  await page.waitForTimeout(800);
  const sumAfter = await page.getAttribute('body', 'data-landscape-sum');
  check(sumAfter !== sumBefore, 'dragging the reference changes the landscape');
  const boxAfter = await page.locator(`#table g.obj[data-id="${reference}"] rect`).first().boundingBox();
  check(Math.abs(boxAfter.x - box.x) > 20, 'the dragged box moved');
  await page.locator('#table-panel').screenshot({ path: join(shots, 'landscape.png') });

  // Undo puts the reference back.
  const worldOf = (id) => page.evaluate((i) => window.srem.state.history.present.objects.find((o) => o.id === i).position.slice(0, 2), id);
  const dragged = await worldOf(reference);
  await page.click('#table', { position: { x: 5, y: 5 } });
  await page.keyboard.press('Control+z');
  const undone = await worldOf(reference);
  check(Math.hypot(undone[0] - dragged[0], undone[1] - dragged[1]) > 0.01, 'Ctrl+Z undoes the drag');
  await page.keyboard.press('Control+Shift+z');
  const redone = await worldOf(reference);
  check(Math.hypot(redone[0] - dragged[0], redone[1] - dragged[1]) < 1e-9, 'Ctrl+Shift+Z redoes it');
  await teachStep(page, nObjects);
  await livePlanStep(page);
  await executeStep(page);
  await cameraStep(page);
  await planTermsStep(page, check);
  await armStep(page, { sends: ['movel('], what: 'the exact URScript programs', shot: 'arm.png' });
  await armTruthSteps(page, { check, at: url });
  await rosArmStep(context);
  await noWebglStep(context);
  await words.run(context, { url, check });
  // Issue 33's runs (tests/browser/runs.mjs): one plan per run, a page that keeps drawing, the replay's speed.
  for (const step of [onePlanPerRunStep, responsivenessStep, replaySpeedStep]) {
    const runsPage = await context.newPage();
    await step(runsPage, { check, url });
    await runsPage.close();
  }
  check(pageErrors.length === 0, `no errors in the page${pageErrors.length ? `: ${pageErrors.join('; ')}` : ''}`);
  console.log(`browser test: passed; screenshots in ${shots}`);
} catch (err) {
  failed = true;
  console.error(`browser test: FAILED: ${err.message}`);
  try {
    const page = context.pages()[0];
    await page.screenshot({ path: join(tmpdir(), 'srem-browser-failure.png') });
    console.error(`state at failure: ${join(tmpdir(), 'srem-browser-failure.png')}; status: ${await page.textContent('#status')}`);
  } catch {
    // The page is gone; nothing more to show.
  }
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
