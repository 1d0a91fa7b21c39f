// Browser steps of issue 33's items 6, 7, 10, 11 and 13: the landscape shows an object the plan
// moves and says which, the status line follows the page's state and keeps its place, errors are
// said in words with the span underlined, a misspelt object gets a clickable fix like a misspelt
// relation, Save asks before it overwrites a scene, and the page has an icon.
//
// Each step takes a page of a running `srem serve` (at `url`) and `check(condition, message)`,
// e2e.mjs's assertion; e2e.mjs calls them in turn.

/** Opens a fresh page at `url` and waits for its welcome. */
async function fresh(page, url) {
  await page.goto(url);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });
}

/** Types `text` into the instruction box, waits for its parse tree, plans it with Enter and waits
 *  for the plan and its replay to end. */
async function planText(page, text) {
  await page.fill('#instruction', text);
  await page.waitForFunction((t) => window.srem.state.parsed?.text === t, text, { timeout: 10000 });
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 30000 });
}

/** Waits until the landscape drawn is of object `id`; whether it came. */
function landscapeOf(page, id) {
  return page
    .waitForFunction((i) => window.srem.state.landscape?.object === i, id, { timeout: 30000 })
    .then(() => true, () => false);
}

// Item 6: "the blue cube in front of the red cube" moves o2, so the landscape shows o2 (not the
// scene's first object, o1, whose field for this goal is flat) and says it is the plan's first
// moving object. A pick of the person's holds for its plan (through a replay); a new plan
// defaults again to its own first moving object.
export async function landscapeObjectStep(page, { url, check }) {
  await fresh(page, url);
  await planText(page, 'put the blue cube in front of the red cube');
  const movable = await page.evaluate(() => window.srem.state.plan.movable);
  check(movable[0] === 'o2', `the plan moves ${movable.join(', ')}`);
  check((await page.inputValue('#ls-object')) === 'o2', `the landscape's object is the plan's first moving one (o2; shown: ${await page.inputValue('#ls-object')})`);
  check(await landscapeOf(page, 'o2'), 'the landscape drawn is o2\'s');
  const { range } = await page.evaluate(() => window.srem.state.landscape);
  check(range[1] > range[0], `o2's field is not flat (energies ${range[0].toPrecision(3)} to ${range[1].toPrecision(3)})`);
  const info = await page.textContent('#ls-info');
  check(info.includes('o2') && info.includes('first object the plan moves'), `the caption says which object it is and why ("${info}")`);
  await page.selectOption('#ls-object', 'o3');
  check(await landscapeOf(page, 'o3'), 'the person can pick another object (o3)');
  await page.$eval('#scrub', (el) => {
    el.value = '0';
    el.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForTimeout(300);
  check((await page.inputValue('#ls-object')) === 'o3', 'the pick holds while the replay moves');
  check(!(await page.textContent('#ls-info')).includes('first object the plan moves'), 'and the caption no longer calls it the default');
  await planText(page, 'put the red cube left of the blue bowl');
  check((await page.inputValue('#ls-object')) === 'o1', `a new plan defaults to its own first moving object (o1; shown: ${await page.inputValue('#ls-object')})`);
  check(await landscapeOf(page, 'o1'), 'and draws its landscape');
}

// Item 7: the status line says what is true now: after Undo takes the scene back from an
// accepted goal it no longer says "goal accepted", after Undo drops a plan it no longer says
// "plan done"; a long error is shown whole in the status log; a new message moves nothing.
export async function statusStep(page, { url, check }) {
  await fresh(page, url);
  const mainTop = () => page.evaluate(() => document.querySelector('main').getBoundingClientRect().top);
  const status = () => page.textContent('#status');
  const topBefore = await mainTop();
  await planText(page, 'put the red cube left of the blue bowl');
  check((await status()).startsWith('plan done'), `a plan ends with "${await status()}"`);
  await page.click('#accept');
  check((await status()).includes('goal accepted'), `Accept says "${await status()}"`);
  await page.click('#undo');
  await page.waitForTimeout(100);
  check(!(await status()).includes('goal accepted'), `after Undo the status no longer says the goal is accepted ("${await status()}")`);
  await page.click('#redo');
  await planText(page, 'put the red cube left of the blue bowl');
  await page.click('#undo');
  await page.waitForTimeout(100);
  const afterUndo = await status();
  check(!afterUndo.includes('plan done') && (await page.evaluate(() => window.srem.state.plan)) === null, `after Undo drops the plan the status no longer says "plan done" ("${afterUndo}")`);
  // A long error: whole in the status log, and the page does not move.
  await page.fill('#instruction', `put the red cube ${'zorgle '.repeat(20)}the blue bowl`);
  await page.waitForSelector('#parse-error:not(:empty)', { timeout: 10000 });
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#status.error', { timeout: 10000 });
  const shown = await status();
  check(shown.length > 120, `a long error reaches the status line (${shown.length} characters)`);
  check(Math.abs((await mainTop()) - topBefore) < 0.5, `the page does not move when a message comes (main's top ${topBefore} → ${await mainTop()} px)`);
  await page.click('#status');
  const log = await page.waitForSelector('#status-log:not([hidden])', { timeout: 5000 }).then(() => page.textContent('#status-log'), () => '');
  check(log.includes(shown), 'a click on the status line shows the whole message in its log');
  check(Math.abs((await mainTop()) - topBefore) < 0.5, 'and the open log moves nothing either');
  await page.click('#status');
  check(await page.isHidden('#status-log'), 'another click closes the log');
}

// Item 10: errors said as a person would, the machine form left in the JSON; the instruction's
// unreadable words underlined.
export async function errorWordsStep(page, { url, check }) {
  await fresh(page, url);
  await page.fill('#set-steps', '3000');
  await page.fill('#instruction', 'put the red cube left of the blue bowl');
  await page.waitForFunction(() => window.srem.state.parsed?.terms?.length > 0, null, { timeout: 10000 });
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#status.error', { timeout: 10000 });
  const said = await page.textContent('#status');
  check(said === 'Steps can be at most 2000 (you asked for 3000)', `too many steps, in words: "${said}"`);
  await page.click('#settings-reset');
  await page.fill('#instruction', 'put the red cube zorgle the blue bowl');
  await page.waitForSelector('#instruction-echo .err', { timeout: 10000 });
  const error = await page.textContent('#parse-error');
  check(!/bytes|\d+\.\.\d+|parse error/.test(error) && error.includes('zorgle'), `an unreadable word, in words: "${error}"`);
  check((await page.textContent('#instruction-echo .err')) === 'zorgle', 'the word is underlined in the instruction box');
}

// Item 11: a misspelt object ("cueb") gets a clickable fix, as a misspelt relation ("lfet of") does.
export async function objectTypoStep(page, { url, check }) {
  await fresh(page, url);
  for (const [typed, fix, fixed] of [
    ['put the red cube lfet of the blue bowl', 'left of', 'put the red cube left of the blue bowl'],
    ['put the red cueb left of the blue bowl', 'the red cube', 'put the red cube left of the blue bowl'],
    ['put the rde cube left of the bleu bowl', 'the red cube', 'put the red cube left of the bleu bowl'],
  ]) {
    await page.fill('#instruction', typed);
    const offered = await page
      .waitForFunction((f) => [...document.querySelectorAll('#parse-error .fix')].some((b) => b.textContent === f), fix, { timeout: 10000 })
      .then(() => true, () => false);
    check(offered, `"${typed}" offers the fix "${fix}" (${(await page.textContent('#parse-error')) || 'nothing'})`);
    if (!offered) return;
    await page.locator('#parse-error .fix', { hasText: fix }).first().click();
    check((await page.inputValue('#instruction')) === fixed, `a click on it makes "${fixed}"`);
  }
  await page.waitForFunction(() => [...document.querySelectorAll('#parse-error .fix')].some((b) => b.textContent === 'the blue bowl'), null, { timeout: 10000 });
  await page.locator('#parse-error .fix', { hasText: 'the blue bowl' }).first().click();
  await page.waitForFunction(() => window.srem.state.parsed?.text === 'put the red cube left of the blue bowl' && !window.srem.state.parsed.error, null, { timeout: 10000 });
  check(true, 'and the fixed instruction reads and grounds');
}

// Item 13: Save over an existing scene asks first (and the server refuses to overwrite unless
// told to); the page has an icon.
export async function smallThingsStep(page, { url, check }) {
  await fresh(page, url);
  const name = `words-${Date.now()}`;
  await page.fill('#scene-name', name);
  await page.click('#scene-save');
  await page.waitForFunction((n) => document.getElementById('status').textContent === `saved ${n}`, name, { timeout: 10000 });
  let asked = null;
  page.once('dialog', (dialog) => {
    asked = dialog.message();
    dialog.dismiss();
  });
  await page.click('#scene-save');
  await page.waitForTimeout(500);
  check(asked !== null && asked.includes(name), `Save over "${name}" asks first (${asked ?? 'it did not ask'})`);
  check(!(await page.textContent('#status')).startsWith('saved'), 'and saves nothing when the person says no');
  page.once('dialog', (dialog) => dialog.accept());
  await page.click('#scene-save');
  await page.waitForFunction((n) => document.getElementById('status').textContent === `saved ${n}`, name, { timeout: 10000 });
  check(true, 'and overwrites when the person says yes');
  const refused = await page.evaluate(async (n) => {
    const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws${location.search}`);
    const reply = await new Promise((resolve) => {
      ws.onmessage = (event) => {
        const msg = JSON.parse(event.data);
        if (msg.type === 'welcome') ws.send(JSON.stringify({ type: 'save_scene', id: 1, name: n, scene: msg.scene }));
        else if (msg.id === 1) resolve(msg);
      };
    });
    ws.close();
    return reply;
  }, name);
  check(refused.type === 'error' && refused.error.kind === 'exists', `the server refuses to overwrite without being told to (${refused.error?.message ?? refused.type})`);
  const icon = await page.evaluate(async () => {
    const r = await fetch('/favicon.ico');
    return { status: r.status, type: r.headers.get('content-type') };
  });
  check(icon.status === 200 && icon.type.startsWith('image/'), `/favicon.ico is an icon (${icon.status}, ${icon.type})`);
}

/** Runs the steps of this module that e2e.mjs runs, each on a page of its own. */
export async function run(context, options) {
  for (const step of [landscapeObjectStep, statusStep, errorWordsStep, objectTypoStep, smallThingsStep]) {
    const page = await context.newPage();
    await step(page, options);
    await page.close();
  }
}
