// The plan's warning, a small panel of its own beside the plan panel: the pairs of terms that
// cannot hold together, as the server finds them by the library's energies before it samples
// (`plan_warning`, and the plan's `conflicts` once done), shown while the plan samples and after,
// until the next plan starts.

import { $ } from './dom.js';

/** Wires the warning line under the plan's buttons to the plan's messages. */
export function createPlanWarningPanel(client) {
  const line = $('plan-warning');
  const show = (conflicts, from) => {
    line.dataset.from = from;
    line.textContent = conflicts.map((c) => `⚠ ${c.message}`).join('\n');
    line.dataset.conflicts = String(conflicts.length);
    line.hidden = conflicts.length === 0;
  };
  client.on('plan_started', () => show([], 'plan_started'));
  client.on('plan_warning', (msg) => show(msg.conflicts, 'plan_warning'));
  client.on('plan_done', (msg) => show(msg.plan?.conflicts ?? [], 'plan_done'));
  return {};
}
