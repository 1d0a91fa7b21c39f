// The scene files in the top bar: the scenes folder's list, Open and Save there, Download and
// Upload a scene file, and a random scene from one of the benchmark's generators (with its
// instruction).

import { $, setOptions, download } from './dom.js';

/**
 * Wires the controls. `hooks` are the page's: present() (the editor's scene), editing(),
 * load(scene, before) (the editor takes a scene from the server; `before()` runs once it is the
 * present), setInstruction(text), withStatus(action, done).
 */
export function createSceneFiles(client, hooks) {
  async function refreshList(names = null) {
    const list = names ?? (await client.request('list_scenes', {}, ['scenes'])).names;
    setOptions($('scene-list'), list.map((name) => ({ value: name, text: name })));
  }

  $('scene-open').onclick = () =>
    hooks.withStatus(async () => {
      const name = $('scene-list').value;
      const msg = await client.request('open_scene', { name }, ['scene']);
      hooks.load(msg.scene, () => {
        $('scene-name').value = name;
      });
      return name;
    }, (name) => `opened ${name}`);
  // Save never replaces a scene unasked: the server refuses (`exists`) unless told to overwrite,
  // and the page asks the person first.
  $('scene-save').onclick = () =>
    hooks.withStatus(async () => {
      if (hooks.editing()) throw new Error('an example is open: press "Back to scene" to save the scene');
      const name = $('scene-name').value.trim();
      const save = (overwrite) => client.request('save_scene', { name, scene: hooks.present(), overwrite }, ['saved']);
      let msg;
      try {
        msg = await save(false);
      } catch (err) {
        if (err.kind !== 'exists') throw err;
        if (!window.confirm(`A scene named "${name}" is in the scenes folder already. Replace it with this one?`)) {
          throw new Error(`not saved: "${name}" is kept as it was (choose another name to save this scene)`);
        }
        msg = await save(true);
      }
      await refreshList();
      return msg.name;
    }, (name) => `saved ${name}`);
  $('scene-download').onclick = () => {
    const blob = new Blob([JSON.stringify(hooks.present(), null, 2)], { type: 'application/json' });
    download(blob, `${$('scene-name').value.trim() || 'scene'}.scene.json`);
  };
  $('scene-upload').onchange = (event) => {
    const file = event.target.files[0];
    event.target.value = '';
    if (!file) return;
    hooks.withStatus(async () => {
      let value;
      try {
        value = JSON.parse(await file.text());
      } catch (err) {
        throw new Error(`${file.name} is not JSON: ${err.message}`);
      }
      const msg = await client.request('set_scene', { scene: value }, ['scene']);
      hooks.load(msg.scene);
      return file.name;
    }, (name) => `uploaded ${name}`);
  };
  $('scene-random').onclick = () =>
    hooks.withStatus(async () => {
      const msg = await client.request('random_scene', { suite: $('suite-list').value, seed: Number($('random-seed').value) || 0 }, ['scene']);
      hooks.load(msg.scene, () => {
        if (msg.instruction) hooks.setInstruction(msg.instruction);
      });
      return $('suite-list').value;
    }, (suite) => `random ${suite} scene`);

  return {
    /** Every welcome: where the scenes folder is, and its scenes. */
    welcome(msg) {
      const folder = `the scenes folder is ${msg.scenes_folder} (srem serve --scenes DIR; without it, scenes/ of the directory the server was started in)`;
      $('scene-list').title = folder;
      $('scenes-folder').textContent = `in ${msg.scenes_folder}`;
      $('scenes-folder').title = folder;
      refreshList(msg.scenes);
    },
    /** The first welcome: the benchmark's generators. */
    suites(suites) {
      setOptions($('suite-list'), suites.map((s) => ({ value: s, text: s })));
      $('scene-random').disabled = suites.length === 0;
    },
  };
}
