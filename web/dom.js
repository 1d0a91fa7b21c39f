// The few DOM helpers the page's panels share: an element by id, an SVG element, a select's
// options, a file download.

const SVG_NS = 'http://www.w3.org/2000/svg';

/** The page's element with id `id`. */
export const $ = (id) => document.getElementById(id);

/** A new SVG element `tag` with `attrs`, appended to `parent` when there is one. */
export function svgEl(tag, attrs = {}, parent = null) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

/** Replaces `select`'s options with `options` ({ value, text }). */
export function setOptions(select, options) {
  select.replaceChildren();
  for (const { value, text } of options) {
    const opt = document.createElement('option');
    opt.value = value;
    opt.textContent = text;
    select.appendChild(opt);
  }
}

/** Downloads `blob` as a file named `name`, through a link clicked once. */
export function download(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  URL.revokeObjectURL(a.href);
}
