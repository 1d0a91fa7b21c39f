// The instruction's parse tree as plain data (predicates, noun phrases, grounded objects), the
// error underline of the instruction text, and which object plays which role.

function phraseDetail(phrase) {
  const parts = [];
  if (phrase.parts?.length) return `list of ${phrase.parts.length}: ${phrase.parts.map((p) => p.text).join(' + ')}`;
  if (phrase.quantifier) parts.push(phrase.quantifier === 'all' ? 'every match' : 'exactly one');
  if (phrase.count) parts.push(`count ${phrase.count}`);
  if (phrase.size) parts.push(phrase.size === 'largest' ? 'the largest' : 'the smallest');
  if (phrase.others) parts.push('not named elsewhere');
  if (phrase.color) parts.push(`colour ${phrase.color}`);
  if (phrase.category) parts.push(`noun ${phrase.category}`);
  for (const rel of phrase.relations ?? []) {
    parts.push(`${rel.concept} ${rel.reference ? `“${rel.reference.text}”` : 'the others'}`);
  }
  return parts.join(', ');
}

/** The text with the characters of `span` ([start, end), string offsets) replaced by `replacement`:
 *  a "did you mean" fix applied. */
export function applySuggestion(text, span, replacement) {
  if (!span) return text;
  const start = Math.max(0, Math.min(text.length, span[0]));
  const end = Math.max(start, Math.min(text.length, span[1]));
  return text.slice(0, start) + replacement + text.slice(end);
}

/** The words the parser left out of the instruction ("ignored: 'slightly', 'the the'"), from the
 *  program's additive `ignored` list ({text, span, reason}); '' when there are none. */
export function ignoredNote(parsed) {
  const ignored = parsed?.program?.ignored ?? [];
  if (!ignored.length) return '';
  return `ignored: ${ignored.map((g) => `'${g.text}'`).join(', ')}`;
}

/** Tree nodes {label, role, detail, span, ids, error, children} for a `parsed` reply. */
export function buildTree(parsed) {
  const predicates = parsed?.program?.predicates ?? [];
  const phrases = parsed?.phrases ?? [];
  let p = 0;
  const phraseNode = (role, phrase) => {
    const grounded = phrases[p++] ?? { ids: [], error: null };
    return {
      label: phrase.text,
      role,
      detail: phraseDetail(phrase),
      span: phrase.span,
      ids: grounded.ids ?? [],
      error: grounded.error ?? null,
      children: [],
    };
  };
  return predicates.map((pred) => {
    const children =
      pred.kind === 'shape'
        ? [phraseNode('members', pred.members)]
        : [phraseNode('subject', pred.subject), phraseNode('reference', pred.reference)];
    return {
      label: pred.concept,
      role: pred.kind,
      detail: pred.kind === 'shape' ? 'shape' : 'relation',
      span: pred.span,
      ids: children.flatMap((c) => c.ids),
      error: null,
      children,
    };
  });
}

/** The text cut into segments [{text, error}] with the error span marked; an empty span at the
 *  end of the text becomes a marked placeholder so it can still be underlined. */
export function underline(text, span) {
  if (!span) return [{ text, error: false }];
  const start = Math.max(0, Math.min(text.length, span[0]));
  const end = Math.max(start, Math.min(text.length, span[1]));
  const segments = [];
  if (start > 0) segments.push({ text: text.slice(0, start), error: false });
  segments.push({ text: end > start ? text.slice(start, end) : '\u2423', error: true });
  if (end < text.length) segments.push({ text: text.slice(end), error: false });
  return segments;
}

/** Byte offsets (as the server gives spans, UTF-8) to JavaScript string offsets. */
export function byteSpanToChars(text, span) {
  if (!span) return null;
  const encoder = new TextEncoder();
  const toChar = (byte) => {
    let bytes = 0;
    let i = 0;
    for (const ch of text) {
      if (bytes >= byte) return i;
      bytes += encoder.encode(ch).length;
      i += ch.length;
    }
    return text.length;
  };
  return [toChar(span[0]), toChar(span[1])];
}

/** Map object id -> role ('subject', 'reference' or 'members') over the whole tree; a subject
 *  role wins over a reference role. */
export function rolesOf(tree) {
  const roles = new Map();
  const rank = { subject: 3, members: 2, reference: 1 };
  for (const pred of tree) {
    for (const child of pred.children) {
      for (const id of child.ids) {
        if ((rank[child.role] ?? 0) > (rank[roles.get(id)] ?? 0)) roles.set(id, child.role);
      }
    }
  }
  return roles;
}
