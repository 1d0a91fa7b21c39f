import { test } from 'node:test';
import assert from 'node:assert/strict';
import { buildTree, underline, byteSpanToChars, rolesOf, applySuggestion, ignoredNote } from '../tree.js';

const np = (text, span, extra = {}) => ({ text, span, color: null, category: null, plural: false, quantifier: 'one', ...extra });

const parsed = {
  program: {
    predicates: [
      { kind: 'relation', concept: 'left', span: [17, 24], subject: np('the red cube', [4, 16], { color: 'red', category: 'cube' }), reference: np('the blue bowl', [25, 38]) },
      { kind: 'shape', concept: 'circle', span: [60, 66], members: np('the rings', [43, 52], { quantifier: 'all', plural: true }) },
    ],
  },
  phrases: [
    { span: [4, 16], text: 'the red cube', ids: ['o1'], error: null },
    { span: [25, 38], text: 'the blue bowl', ids: ['o3'], error: null },
    { span: [43, 52], text: 'the rings', ids: ['o5', 'o6'], error: null },
  ],
};

test('the tree has predicates with their phrases and groundings', () => {
  const tree = buildTree(parsed);
  assert.equal(tree.length, 2);
  assert.equal(tree[0].label, 'left');
  assert.deepEqual(tree[0].children.map((c) => [c.role, c.label, c.ids]), [['subject', 'the red cube', ['o1']], ['reference', 'the blue bowl', ['o3']]]);
  assert.match(tree[0].children[0].detail, /colour red/);
  assert.deepEqual(tree[1].children[0].ids, ['o5', 'o6']);
  assert.deepEqual(tree[1].ids, ['o5', 'o6']);
  assert.deepEqual(buildTree(null), []);
  assert.deepEqual(buildTree({ program: null, phrases: [] }), []);
});

test('roles: subjects win over references', () => {
  const tree = buildTree(parsed);
  const roles = rolesOf(tree);
  assert.equal(roles.get('o1'), 'subject');
  assert.equal(roles.get('o3'), 'reference');
  assert.equal(roles.get('o5'), 'members');
  tree[1].children[0].ids.push('o3');
  assert.equal(rolesOf(tree).get('o3'), 'members');
});

test('underline marks the error span, or a placeholder at the end', () => {
  assert.deepEqual(underline('put the cube zorp', [13, 17]), [{ text: 'put the cube ', error: false }, { text: 'zorp', error: true }]);
  assert.deepEqual(underline('abc', null), [{ text: 'abc', error: false }]);
  const end = underline('put the', [7, 7]);
  assert.equal(end.length, 2);
  assert.ok(end[1].error && end[1].text.length > 0);
  assert.deepEqual(underline('a b c', [2, 3]).map((s) => s.text), ['a ', 'b', ' c']);
});

test('byte spans become character spans', () => {
  assert.deepEqual(byteSpanToChars('abc def', [4, 7]), [4, 7]);
  // "é" is two bytes in UTF-8.
  assert.deepEqual(byteSpanToChars('é zorp', [3, 7]), [2, 6]);
  assert.equal(byteSpanToChars('x', null), null);
});

test('a suggestion replaces the error span', () => {
  const text = 'put the cube lefft of the bowl';
  assert.equal(applySuggestion(text, [13, 21], 'left of'), 'put the cube left of the bowl');
  assert.equal(applySuggestion(text, null, 'left of'), text);
});

test('phrase details name lists, counts, sizes and relations', () => {
  const tree = buildTree({
    program: {
      predicates: [
        {
          kind: 'relation', concept: 'left', span: [0, 1],
          subject: np('the red cube and the blue cube', [4, 34], { parts: [np('the red cube', [4, 16]), np('the blue cube', [21, 34])] }),
          reference: np('the big bowl that is behind the ring', [43, 79], {
            category: 'bowl', size: 'largest', count: null,
            relations: [{ concept: 'behind', span: [60, 66], reference: np('the ring', [67, 75]) }],
          }),
        },
      ],
    },
    phrases: [],
  });
  assert.equal(tree[0].children[0].detail, 'list of 2: the red cube + the blue cube');
  assert.match(tree[0].children[1].detail, /the largest/);
  assert.match(tree[0].children[1].detail, /behind “the ring”/);
});

test('the words the parser left out are listed, and nothing when none', () => {
  assert.equal(ignoredNote(parsed), '');
  assert.equal(ignoredNote(null), '');
  const withIgnored = {
    ...parsed,
    program: {
      ...parsed.program,
      ignored: [
        { text: 'slightly', span: [0, 8], reason: 'adverb' },
        { text: 'the', span: [13, 16], reason: 'doubled' },
      ],
    },
  };
  assert.equal(ignoredNote(withIgnored), "ignored: 'slightly', 'the'");
});
