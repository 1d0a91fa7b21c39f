// What "Use perceived scene" will do, as plain data: the server's matching of the perceived
// objects to the tab's scene (`seen.matching`: matched objects keep their ids, new ones get fresh
// `p` ids) told in words, with the ids it could not match, for the Camera panel.

/** The scene to use and what to say of it. `matching` is the `seen` message's; `known` the scene
 *  the camera looked at. Returns `{scene, lines, summary, notSeen, added}`: one line per perceived
 *  object, a sentence of what matched and what did not, and the unmatched ids. */
export function perceivedSummary(matching, known) {
  const byId = new Map(known.objects.map((o) => [o.id, o]));
  const matched = new Map(matching.matched.map((m) => [m.id, m]));
  const lines = matching.scene.objects.map((o) => {
    const m = matched.get(o.id);
    const where = `at x ${o.position[0].toFixed(3)} y ${o.position[1].toFixed(3)}, ${o.size.map((s) => (100 * s).toFixed(1)).join(' × ')} cm`;
    if (!m) return `${o.id}: ${o.color} ${o.category} ${where} (new: matches no object of the scene)`;
    const shape = m.perceived_category === o.category ? '' : `, its shape unclear, kept as ${o.category}`;
    return `${o.id}: ${o.color} ${o.category} ${where} (seen as ${m.perceived_id}${shape})`;
  });
  const name = (id, scene) => {
    const o = scene.get(id);
    return o ? `${id} (${o.color} ${o.category})` : id;
  };
  const perceivedById = new Map(matching.scene.objects.map((o) => [o.id, o]));
  const parts = [`${matching.matched.length} of ${known.objects.length} objects matched, keeping their ids`];
  if (matching.not_seen.length) parts.push(`not seen: ${matching.not_seen.map((id) => name(id, byId)).join(', ')}`);
  if (matching.added.length) parts.push(`new: ${matching.added.map((id) => name(id, perceivedById)).join(', ')}`);
  return {
    scene: matching.scene,
    lines,
    summary: `${parts.join('; ')}.`,
    notSeen: [...matching.not_seen],
    added: [...matching.added],
  };
}
