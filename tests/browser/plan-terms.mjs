// Browser step of a plan's terms (issue 33, item 9): two terms that cannot hold together are said
// before the plan is done, and a clause said twice is one term.
//
// `check(condition, message)` is e2e.mjs's: it throws when the condition is false.

/** Plans `text` with Enter and waits until the plan is done. */
async function planText(page, text) {
  await page.fill('#instruction', text);
  // The parse of this text, not the previous one's tree still on screen.
  await page.waitForFunction((t) => window.srem.state.parsed?.text === t, text, { timeout: 10000 });
  await page.waitForSelector('#parse-tree li .concept', { timeout: 10000 });
  await page.focus('#instruction');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-plan="running"]', { timeout: 10000 }).catch(() => {});
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
}

/** On the page's scene (the default one): a contradiction warned of, a repeat merged. */
export async function planTermsStep(page, check) {
  // The warning comes before the plan ends: noted the moment the line first shows.
  await page.evaluate(() => {
    const line = document.getElementById('plan-warning');
    window.sremWarned = null;
    if (!line) return;
    new MutationObserver(() => {
      if (!line.hidden && window.sremWarned === null) window.sremWarned = { from: line.dataset.from, plan: document.body.dataset.plan };
    }).observe(line, { attributes: true, childList: true, subtree: true });
  });
  await planText(page, 'put the red cube left of the blue bowl and right of the blue bowl');
  const during = await page.evaluate(() => window.sremWarned);
  const after = await page.evaluate(() => {
    const line = document.getElementById('plan-warning');
    return line && !line.hidden ? line.textContent : null;
  });
  check(/left/.test(after ?? '') && /right/.test(after ?? ''), `a contradiction is said: "${after ?? 'nothing said'}"`);
  check(during?.from === 'plan_warning' && during?.plan === 'running', `and said while the plan was still sampling (${JSON.stringify(during)})`);
  const clause = 'put the red cube left of the blue bowl';
  await planText(page, Array(6).fill(clause).join(' and '));
  const terms = await page.evaluate(() => window.srem.state.parsed?.terms?.length ?? null);
  const warning = await page.evaluate(() => document.getElementById('plan-warning')?.hidden ?? true);
  check(terms === 1 && warning, `a clause said six times is one term (${terms}), and no warning stays`);
}
