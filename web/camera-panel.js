// The Camera panel: asks the server to render the tab's scene through one of the simulator's
// cameras and perceive it, shows the colour and depth images with the perceived boxes drawn on
// them, and hands the perceived scene to the page to plan on: the objects it matched to the
// scene's under their ids, and says which it could not match.

import { perceivedSummary } from './perceived.js';

const SVG_NS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);

/** `usePerceived(scene)` replaces the tab's scene with a perceived one; `present()` is the scene
 *  the camera looks at; `setStatus(text, isError)`. */
export function createCameraPanel(client, { usePerceived, present, setStatus }) {
  let perceived = null;

  function show(msg, known) {
    const told = perceivedSummary(msg.matching, known);
    perceived = told.scene;
    $('camera-images').hidden = false;
    $('camera-rgb').src = `data:image/png;base64,${msg.rgb_png_base64}`;
    $('camera-depth').src = `data:image/png;base64,${msg.depth_preview_png_base64}`;
    const svg = $('camera-boxes');
    svg.setAttribute('viewBox', `0 0 ${msg.width} ${msg.height}`);
    svg.setAttribute('preserveAspectRatio', 'none');
    svg.replaceChildren();
    msg.boxes_px.forEach((corners, k) => {
      if (corners.some((c) => c == null || c.some((v) => v == null))) return;
      const polygon = document.createElementNS(SVG_NS, 'polygon');
      polygon.setAttribute('points', corners.map((c) => c.join(',')).join(' '));
      polygon.setAttribute('fill', 'none');
      polygon.setAttribute('stroke', '#ffffff');
      polygon.setAttribute('stroke-width', String(Math.max(1.5, msg.width / 320)));
      polygon.setAttribute('vector-effect', 'non-scaling-stroke');
      polygon.dataset.id = perceived.objects[k]?.id ?? '';
      svg.appendChild(polygon);
    });
    const list = $('camera-objects');
    list.replaceChildren();
    for (const line of told.lines) {
      const li = document.createElement('li');
      li.textContent = line;
      list.appendChild(li);
    }
    const said = $('camera-match');
    said.textContent = told.summary;
    said.dataset.notSeen = told.notSeen.join(' ');
    said.dataset.added = told.added.join(' ');
    said.hidden = false;
    $('use-perceived').disabled = perceived.objects.length === 0;
    setStatus(`the ${msg.camera} camera sees ${perceived.objects.length} object${perceived.objects.length === 1 ? '' : 's'}`);
  }

  async function look() {
    $('look').disabled = true;
    try {
      setStatus('rendering and perceiving…');
      const known = present();
      show(await client.request('look', { camera: $('look-camera').value }, ['seen']), known);
    } catch (err) {
      setStatus(err.message, true);
    } finally {
      $('look').disabled = false;
    }
  }

  $('look').onclick = look;
  $('use-perceived').onclick = () => {
    if (perceived) usePerceived(structuredClone(perceived));
  };

  return {
    /** The scene changed: what the camera saw is of the old one. */
    sceneChanged() {
      perceived = null;
      $('use-perceived').disabled = true;
      $('camera-match').hidden = true;
    },
  };
}
