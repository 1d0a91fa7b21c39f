// Browser steps of "Use perceived scene" (issue 33, item 8): the camera looks at the tab's scene,
// and the scene it hands back keeps the id of every object it matched to one the page had, shows
// the category the perception found (the page's own where the shape said nothing), and the panel
// names, before it is used, every object it could not match, known ones not seen and new ones alike.
//
// `check(condition, message)` is e2e.mjs's: it throws when the condition is false.

/** Looks through `camera`, uses the perceived scene, checks what it kept and said, and undoes it. */
export async function perceivedSceneStep(page, check, camera = 'top') {
  const before = await page.evaluate(() => structuredClone(window.srem.state.history.present.objects));
  await page.selectOption('#look-camera', camera);
  await page.click('#look');
  await page.waitForFunction(() => !document.getElementById('look').disabled && !document.getElementById('camera-images').hidden, null, { timeout: 60000 });
  // What the panel says before it is used: what matched, and what did not.
  const said = await page.evaluate(() => {
    const el = document.getElementById('camera-match');
    return el && !el.hidden ? { text: el.textContent, notSeen: el.dataset.notSeen, added: el.dataset.added } : null;
  });
  await page.click('#use-perceived');
  const after = await page.evaluate(() => structuredClone(window.srem.state.history.present.objects));
  const known = new Map(before.map((o) => [o.id, o]));
  const kept = after.filter((o) => known.has(o.id));
  // A kept id is the same object: its colour, and where it stood (within 3 cm; settling moves a little).
  const sameObject = kept.filter((o) => {
    const k = known.get(o.id);
    return k.color === o.color && Math.hypot(k.position[0] - o.position[0], k.position[1] - o.position[1]) < 0.03;
  });
  check(
    kept.length * 2 > before.length && sameObject.length === kept.length,
    `Use perceived scene keeps the ids of the objects it matched (${kept.map((o) => o.id).join(', ') || 'none'} of ${before.length}), each the same object`,
  );
  const vague = kept.filter((o) => o.category === 'object' && known.get(o.id).category !== 'object');
  check(vague.length === 0, `a matched object keeps a category (${kept.map((o) => `${o.id} ${o.color} ${o.category}`).join(', ')})`);
  const split = (s) => (s ? s.split(' ').filter(Boolean) : []);
  const notSeen = before.filter((o) => !after.some((a) => a.id === o.id)).map((o) => o.id);
  const added = after.filter((o) => !known.has(o.id)).map((o) => o.id);
  check(
    said !== null && split(said.notSeen).sort().join(' ') === [...notSeen].sort().join(' ') && split(said.added).sort().join(' ') === [...added].sort().join(' '),
    `the camera panel names what it could not match (not seen: ${notSeen.join(', ') || 'none'}; new: ${added.join(', ') || 'none'}): "${said?.text ?? 'nothing said'}"`,
  );
  await page.click('#table', { position: { x: 5, y: 5 } });
  await page.keyboard.press('Control+z');
  const undone = await page.evaluate(() => window.srem.state.history.present.objects.map((o) => o.id));
  check(JSON.stringify(undone) === JSON.stringify(before.map((o) => o.id)), 'Ctrl+Z gives the scene back');
}
