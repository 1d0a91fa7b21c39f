import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

// The page's module structure, read from web/*.js: panels reach each other only through the hooks
// main.js gives them, the plain modules touch no DOM, and every module is loaded by the page.
const web = join(dirname(fileURLToPath(import.meta.url)), '..');
const sources = new Map(readdirSync(web).filter((f) => f.endsWith('.js')).map((f) => [f, readFileSync(join(web, f), 'utf8')]));
// Static imports and the 3D view's dynamic one, of the page's own modules.
const importsOf = (source) => [...source.matchAll(/(?:from|import\()\s*'\.\/([a-z0-9-]+\.js)'/g)].map((m) => m[1]);
const isPanel = (source) => /export function create[A-Z]\w*\(/.test(source);
const panels = [...sources].filter(([, s]) => isPanel(s)).map(([f]) => f);
// Where the DOM, the socket and three.js are: the page's wiring, its DOM helpers, the client and the 3D view.
const EDGES = ['main.js', 'dom.js', 'client.js', 'view3d.js'];
const plain = [...sources.keys()].filter((f) => !panels.includes(f) && !EDGES.includes(f));

test('the structure is read from what is there', () => {
  assert.ok(panels.length >= 12, `panels: ${panels.join(', ')}`);
  for (const f of ['plan-panel.js', 'table-panel.js', 'execution-panel.js', 'teach-panel.js']) assert.ok(panels.includes(f), f);
  for (const f of ['plan.js', 'table.js', 'keys.js', 'replay.js', 'edit.js']) assert.ok(plain.includes(f), f);
  assert.deepEqual(importsOf("import { a } from './x.js';\nconst m = await import('./view3d.js');"), ['x.js', 'view3d.js']);
});

test('no panel imports another: main.js creates every panel and wires them', () => {
  for (const panel of panels) {
    const others = importsOf(sources.get(panel)).filter((f) => panels.includes(f));
    assert.deepEqual(others, [], `${panel} imports ${others.join(', ')}`);
  }
  const wired = importsOf(sources.get('main.js'));
  for (const panel of panels) assert.ok(wired.includes(panel), `main.js creates ${panel}`);
});

test('the plain modules touch no DOM and import no panel', () => {
  for (const f of plain) {
    const source = sources.get(f);
    const bad = importsOf(source).filter((g) => panels.includes(g) || EDGES.includes(g));
    assert.deepEqual(bad, [], `${f} imports ${bad.join(', ')}`);
    assert.ok(!/\b(document|window)\./.test(source), `${f} reaches the DOM`);
  }
});

test('every module of web/ is loaded by the page', () => {
  const seen = new Set(['main.js']);
  const queue = ['main.js'];
  while (queue.length) {
    for (const f of importsOf(sources.get(queue.pop()))) {
      assert.ok(sources.has(f), `${f} exists`);
      if (!seen.has(f)) {
        seen.add(f);
        queue.push(f);
      }
    }
  }
  assert.deepEqual([...sources.keys()].filter((f) => !seen.has(f)), []);
});
