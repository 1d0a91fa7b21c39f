// The instruction box: the text parsed on the server as it is typed (`parse`, the newest reply
// kept), its echo with the erroneous words underlined, the parse error with one button per
// suggested fix, and the tree of what it asks for (predicates, their roles and the objects each
// names; hovering a node outlines its objects on the table).

import { buildTree, underline, byteSpanToChars, applySuggestion, ignoredNote } from './tree.js';
import { ROLE_COLORS } from './colors.js';
import { $ } from './dom.js';

/** `hooks` are the page's: setHover(ids|null), rendered() (after each render: the term select
 *  and the table follow), parsed() (a new parse came: the object select and the landscape follow). */
export function createInstructionPanel(client, hooks) {
  let parsed = null;
  let tree = [];
  let parseId = 0;
  let timer = null;

  function schedule(delayMs = 150) {
    clearTimeout(timer);
    timer = setTimeout(() => {
      const text = $('instruction').value;
      if (!text.trim()) {
        parsed = null;
        tree = [];
        render();
        return;
      }
      parseId = client.send('parse', { text });
    }, delayMs);
  }

  function hoverable(el, ids) {
    el.addEventListener('mouseenter', () => hooks.setHover(ids));
    el.addEventListener('mouseleave', () => hooks.setHover(null));
  }

  function renderError(text, error) {
    // The server's words for the person (`human`) where it has them; the machine form stays in `message`.
    $('parse-error').textContent = error ? (error.human ?? error.message) : '';
    for (const suggestion of error?.suggestions ?? []) {
      const fix = document.createElement('button');
      fix.className = 'fix';
      fix.textContent = suggestion;
      fix.title = 'use this instead of the underlined words';
      fix.addEventListener('click', () => {
        $('instruction').value = applySuggestion(text, byteSpanToChars(text, error.span), suggestion);
        schedule(0);
      });
      $('parse-error').appendChild(fix);
    }
  }

  function childNode(child) {
    const cnode = document.createElement('span');
    cnode.className = 'node';
    const role = document.createElement('span');
    role.className = 'role';
    role.textContent = `${child.role}:`;
    role.style.color = ROLE_COLORS[child.role];
    const label = document.createElement('span');
    label.textContent = `“${child.label}”`;
    const detail = document.createElement('span');
    detail.className = 'role';
    detail.textContent = ` (${child.detail})`;
    const ids = document.createElement('span');
    ids.className = child.error ? 'bad' : 'ids';
    ids.textContent = child.error ? `✗ ${child.error.human ?? child.error.message}` : `→ ${child.ids.join(', ')}`;
    cnode.append(role, label, detail, ids);
    hoverable(cnode, child.ids);
    return cnode;
  }

  function render() {
    const text = $('instruction').value;
    const shown = parsed && parsed.text === text ? parsed : null;
    const echo = $('instruction-echo');
    echo.replaceChildren();
    const error = shown?.error ?? null;
    for (const seg of underline(text, error ? byteSpanToChars(text, error.span) : null)) {
      const span = document.createElement('span');
      span.textContent = seg.text;
      if (seg.error) span.className = 'err';
      echo.appendChild(span);
    }
    renderError(text, error);
    const list = $('parse-tree');
    list.replaceChildren();
    for (const pred of tree) {
      const li = document.createElement('li');
      const node = document.createElement('span');
      node.className = 'node';
      node.innerHTML = `<span class="role">${pred.detail}</span><span class="concept"></span>`;
      node.querySelector('.concept').textContent = pred.label;
      hoverable(node, pred.ids);
      li.appendChild(node);
      const ul = document.createElement('ul');
      for (const child of pred.children) {
        const cli = document.createElement('li');
        cli.appendChild(childNode(child));
        ul.appendChild(cli);
      }
      li.appendChild(ul);
      list.appendChild(li);
    }
    const note = ignoredNote(parsed);
    if (note && tree.length) {
      const li = document.createElement('li');
      li.className = 'ignored';
      li.textContent = note;
      list.appendChild(li);
    }
    hooks.rendered();
  }

  client.on('parsed', (msg) => {
    if (msg.id !== parseId) return;
    parsed = msg;
    tree = buildTree(msg);
    render();
    hooks.parsed();
  });
  $('instruction').addEventListener('input', () => {
    render();
    schedule();
  });

  return {
    /** Parses the instruction again after `delayMs` (later keystrokes restart the wait). */
    schedule,
    /** The newest parse (the `parsed` reply), or null. */
    get parsed() {
      return parsed;
    },
    /** The parse as a tree (tree.js `buildTree`). */
    get tree() {
      return tree;
    },
    /** The instruction as typed. */
    text: () => $('instruction').value,
    setText(text) {
      $('instruction').value = text;
    },
  };
}
