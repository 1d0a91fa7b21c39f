// The Camera panel: asks the server to render the tab's scene through one of the simulator's
// cameras and perceive it, shows the colour and depth images with the perceived boxes drawn on
// them, and hands the perceived scene to the page to plan on.

const SVG_NS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);

/** `usePerceived(scene)` replaces the tab's scene with a perceived one; `setStatus(text, isError)`. */
export function createCameraPanel(client, { usePerceived, setStatus }) {
  let perceived = null;

  function show(msg) {
    perceived = msg.perceived;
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
    for (const o of perceived.objects) {
      const li = document.createElement('li');
      li.textContent = `${o.id}: ${o.color} ${o.category} at x ${o.position[0].toFixed(3)} y ${o.position[1].toFixed(3)}, ${o.size.map((s) => (100 * s).toFixed(1)).join(' × ')} cm`;
      list.appendChild(li);
    }
    $('use-perceived').disabled = perceived.objects.length === 0;
    setStatus(`the ${msg.camera} camera sees ${perceived.objects.length} object${perceived.objects.length === 1 ? '' : 's'}`);
  }

  async function look() {
    $('look').disabled = true;
    try {
      setStatus('rendering and perceiving…');
      show(await client.request('look', { camera: $('look-camera').value }, ['seen']));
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
    },
  };
}
