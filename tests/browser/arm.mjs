// Browser steps for the Arm panel's truth (issue 33, items 3–5), against `srem serve --arm fake`:
// every line the panel shows is current and in words (the checks after a Preview and a Step, the
// preview line after steps ran, the token's expiry), what the fake's table holds rests where it
// would physically rest, and a Stop mid-run leaves a way back home (Move home, previewed, armed and
// stepped like any plan, then the plan arms again; Jog home on a fake). e2e.mjs calls
// `armTruthSteps`; `node tests/browser/arm.mjs` runs them alone against SREM_URL.

import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

/** Text that leaks a programmer's form into the panel (`Ok("RUNNING")`, `Some(7)`, `None`). */
const RAW = /\b(Ok|Err|Some)\(|\bNone\b/;

/** The panel's last answer in words ('' on a page without the line). */
async function said(page) {
  return (await page.$('#arm-said')) ? page.textContent('#arm-said') : '';
}

async function checkLines(page) {
  return page.$$eval('#arm-check-list li', (lis) => lis.map((li) => li.textContent));
}

/** Waits for the panel's next answer to an arm request (`data-arm-answers` counts them). */
async function answered(page, act) {
  const before = await page.getAttribute('body', 'data-arm-answers');
  await act();
  await page.waitForFunction((b) => document.body.dataset.armAnswers !== b, before, { timeout: 60000 });
}

/** Previews (with `button`), ticks the cell clear and arms; what the panel said of it. */
async function previewAndArm(page, button = '#arm-preview') {
  await page.click(button);
  await page.waitForSelector('body[data-arm="previewed"]', { timeout: 60000 });
  await page.check('#arm-cell-clear');
  await page.click('#arm-enable');
  await page.waitForSelector('body[data-arm="armed"], body[data-arm="error"]', { timeout: 30000 });
  return { armed: (await page.getAttribute('body', 'data-arm')) === 'armed', said: (await said(page)) || (await page.textContent('#status')) };
}

async function previewArmStep(page, check, what) {
  const { armed, said: line } = await previewAndArm(page);
  check(armed, `${what} arms (${line})`);
}

/** After a run that left the arm away from home: Preview and Arm are refused saying to press
 *  Move home; Move home previews one step home, arms and runs; then the plan arms again. */
async function refusedThenHome(page, check, after) {
  const { said: refusal } = await previewAndArm(page);
  check(refusal.includes('from home') && refusal.includes('press Move home'), `after ${after}, Arm is refused and says what to do ("${refusal}")`);
  const home = await previewAndArm(page, '#arm-home');
  const script = await page.textContent('#arm-script-text');
  check(script.includes('(home)') && !script.includes('(o'), 'Move home previews one step home, no object moved');
  check((await page.textContent('#arm-preview-info')).startsWith('the way home'), 'the preview line says it is the way home');
  check(home.armed, `Move home arms (${home.said})`);
  await page.click('#arm-step');
  await page.waitForSelector('body[data-arm="ran"], body[data-arm="error"]', { timeout: 120000 });
  check((await page.getAttribute('body', 'data-arm')) === 'ran', `Move home runs (${await said(page)})`);
  await previewArmStep(page, check, `after ${after} and Move home, the plan`);
}

/** Steps the armed preview and presses Stop 1.5 s into the step (the fake moves in real time). */
async function stopMidStep(page) {
  await page.click('#arm-step');
  await page.waitForSelector('body[data-arm="running"]', { timeout: 10000 });
  await page.waitForTimeout(1500);
  await page.click('#arm-stop');
  await page.waitForSelector('body[data-arm="stopped"], body[data-arm="error"]', { timeout: 20000 });
}

/** Each object of `scene` rests on the table or on the top of what is under its centre. */
function floating(scene) {
  const out = [];
  for (const o of scene.objects) {
    const bottom = o.position[2] - o.size[2] / 2;
    const supports = [0, ...scene.objects.filter((p) => p !== o
      && Math.abs(p.position[0] - o.position[0]) <= p.size[0] / 2
      && Math.abs(p.position[1] - o.position[1]) <= p.size[1] / 2).map((p) => p.position[2] + p.size[2] / 2)];
    if (!supports.some((top) => Math.abs(top - bottom) <= 0.002)) out.push(`${o.id} at z = ${o.position[2].toFixed(3)}`);
  }
  return out;
}

/** What these steps plan: it moves the blue cube, which e2e.mjs's Arm step (the red cube's plan,
 *  run first on the same fake) leaves where it was, so its pick finds it on the fake's table. */
const INSTRUCTION = 'put the blue cube left of the green bowl';

/** Opens the page at `at` and plans [`INSTRUCTION`] on the default scene. */
async function plan(page, at) {
  await page.goto(at);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });
  await page.fill('#instruction', INSTRUCTION);
  await page.waitForSelector('#parse-tree li .concept', { timeout: 10000 });
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
}

/** Items 4, 5 and 3 on the fake UR served at `at`. */
export async function armTruthSteps(page, { check, at }) {
  await plan(page, at);
  if (!(await page.isVisible('#arm-panel'))) {
    check(!process.env.CI, 'the server drives no arm (start it with --arm fake); the Arm truth steps are skipped');
    return;
  }
  // Earlier steps may have left the fake's arm anywhere (a step, the calibration's jogs): home.
  if (await page.isVisible('#arm-jog-home')) await answered(page, () => page.click('#arm-jog-home'));
  // 4: the checks are current after a Preview, and in words.
  await page.click('#arm-checks');
  await page.waitForFunction(() => document.querySelectorAll('#arm-check-list li').length > 0, null, { timeout: 20000 });
  const before = await checkLines(page);
  check(before.every((l) => !RAW.test(l)), `the checks are in words (${before.filter((l) => RAW.test(l)).join(' | ') || 'none raw'})`);
  await page.click('#arm-preview');
  await page.waitForSelector('body[data-arm="previewed"]', { timeout: 60000 });
  await page.waitForFunction(() => [...document.querySelectorAll('#arm-check-list li')].some((li) => li.textContent.includes('preview digest matches') && li.className === 'ok'), null, { timeout: 10000 })
    .catch(() => null);
  const afterPreview = await checkLines(page);
  check(!afterPreview.some((l) => l.includes('no preview')) && afterPreview.some((l) => l.startsWith('✓ preview digest matches')),
    `right after Preview the checks know the preview (${afterPreview.filter((l) => l.includes('digest')).join(' | ')})`);
  await page.check('#arm-cell-clear');
  await page.click('#arm-enable');
  await page.waitForSelector('body[data-arm="armed"]', { timeout: 30000 });
  await page.click('#arm-step');
  await page.waitForSelector('body[data-arm="ran"], body[data-arm="error"]', { timeout: 120000 });
  check((await page.getAttribute('body', 'data-arm')) === 'ran', `one step runs (${await said(page)})`);
  const info = await page.textContent('#arm-preview-info');
  check(!info.includes('nothing has moved') && info.includes('step 1'), `after a step the preview line says what ran ("${info}")`);
  const afterStep = await checkLines(page);
  check(afterStep.some((l) => l.includes('arm where the last step ended')), `after a step the checks are read again (${afterStep.length} lines)`);

  // 5: what the fake's table holds rests where it would physically rest.
  await page.click('#arm-accept');
  const accepted = await page.evaluate(() => window.srem.state.history.present);
  const up = floating(accepted);
  check(up.length === 0, `the arm's accepted scene rests on the table (${up.join(', ') || 'all resting'})`);
  await page.keyboard.press('Control+z');

  // 3: an unfinished run (step 1 of 2 ran), then a Stop mid-step: each time Arm is refused and
  // says what to do, Move home brings the arm back, and the plan arms again.
  await plan(page, at);
  await refusedThenHome(page, check, 'an unfinished run');
  await stopMidStep(page);
  await refusedThenHome(page, check, 'a Stop mid-step');

  // 4: the token runs out: the panel says so, nothing says armed.
  await page.waitForFunction(() => document.getElementById('arm-step').disabled, null, { timeout: 75000 });
  await page.waitForTimeout(1000);
  const status = await page.textContent('#status');
  const line = await said(page);
  check(!/armed for/.test(status) && /expired/.test(line) && (await page.textContent('#arm-token')) === '',
    `when the token runs out the panel says so ("${line}"; status "${status}")`);

  // 3, on a fake: Jog home after another Stop, then the plan arms again.
  await previewArmStep(page, check, 'the plan again');
  await stopMidStep(page);
  check((await page.textContent('#arm-jog-home')).includes('fake'), 'Jog home says it is for a fake only');
  await answered(page, () => page.click('#arm-jog-home'));
  await previewArmStep(page, check, 'after Jog home, the plan');
  await page.click('#arm-stop');
  await page.waitForSelector('body[data-arm="stopped"]', { timeout: 20000 });

  // 4: a new plan voids the preview, and the listed checks say so (not the old "matches").
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  const voided = await page.waitForFunction(() => [...document.querySelectorAll('#arm-check-list li')]
    .some((li) => li.textContent === '✗ preview digest matches: no preview'), null, { timeout: 20000 }).then(() => true, () => false);
  check(voided, `after a new plan the checks no longer judge the old preview (${(await checkLines(page)).filter((l) => l.includes('digest')).join(' | ')})`);
}

/** On the fake rosbridge (a page with a plan): Move home is refused saying a ROS 2 arm keeps no
 *  recorded home and what to do instead; Jog home is there for the fake. */
export async function armRosHomeStep(page, { check }) {
  await page.click('#arm-home');
  await page.waitForSelector('body[data-arm="error"]', { timeout: 30000 });
  const why = await said(page);
  check(why.includes('no recorded home') && why.includes('preview the plan again'), `a ROS 2 arm says why it has no Move home ("${why}")`);
  check(await page.isVisible('#arm-jog-home'), 'Jog home is offered on the fake rosbridge');
}

// Alone: `SREM_URL=http://127.0.0.1:PORT/ node tests/browser/arm.mjs` against `srem serve --arm fake`.
if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const { chromium } = await import('playwright-core');
  // ARM_SOFT=1 reports every failed check and goes on (to record how a page without the fixes fails).
  const soft = Boolean(process.env.ARM_SOFT);
  let misses = 0;
  const check = (ok, message) => {
    if (!ok && !soft) throw new Error(`check failed: ${message}`);
    if (!ok) misses += 1;
    console.log(`${ok ? 'ok' : 'NOT OK'} - ${message}`);
  };
  const profile = mkdtempSync(join(tmpdir(), 'srem-arm-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1500, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run'],
  });
  let failed = false;
  try {
    await armTruthSteps(context.pages()[0] ?? (await context.newPage()), { check, at: process.env.SREM_URL });
    if (misses) throw new Error(`${misses} checks failed`);
    console.log('arm steps: passed');
  } catch (err) {
    failed = true;
    console.error(`arm steps: FAILED: ${err.message.split('\n')[0]}`);
    const page = context.pages()[0];
    console.error(`  data-arm ${await page.getAttribute('body', 'data-arm')}; said: ${await said(page)}; status: ${await page.textContent('#status')}`);
  } finally {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  }
  process.exit(failed ? 1 : 0);
}
