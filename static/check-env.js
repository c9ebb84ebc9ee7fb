// The env checker's report (Part 3), one card per env, side by side: the verdict, the checks that
// passed, the warnings and the errors with what to do about them, and the same report as the
// command line prints it. Mounted on `<div class="widget check-env" data-env data-envs>`
// placeholders; the checks run on the server (src/rl/env/check.rs).

import { api } from './api.js';
import { el, errorContent, fmt, wideScreen } from './ui.js';

let mounted = 0;

export async function mount(root) {
  const ids = (root.dataset.envs || root.dataset.env || '').split(/\s+/).filter(Boolean);
  if (!ids.length) throw new Error('nenhum ambiente para verificar');
  const uid = `ce${mounted++}`;
  const reports = await Promise.all(
    ids.map((id) =>
      api(`/api/envs/${encodeURIComponent(id)}/check`).then(
        (report) => ({ id, report }),
        (error) => ({ id, error }),
      ),
    ),
  );
  const failures = reports.filter((r) => r.error);
  if (failures.length === reports.length) throw failures[0].error;
  root.replaceChildren(
    el(
      'div',
      { class: 'ce-cards', dataset: { count: reports.length } },
      reports.map((r, i) => (r.error ? errorCard(r.id, r.error) : card(r.report, `${uid}-${i}`))),
    ),
  );
  // The reports come with the mount: nothing else to start.
  root.dataset.started = 'true';
}

/** The one-line description of each check, read from the report's text (`✅ code — description`). */
function descriptions(text) {
  const out = new Map();
  for (const line of String(text || '').split('\n')) {
    const m = line.match(/^(?:✅|⚠️|❌)\s*(\S+)\s+—\s+(.+)$/u);
    if (m) out.set(m[1], m[2]);
  }
  return out;
}

function verdict(report) {
  const e = report.errors.length;
  const w = report.warnings.length;
  const plural = (n, one, many) => `${fmt.int(n)} ${n === 1 ? one : many}`;
  if (e) return { kind: 'error', icon: '✗', text: `${plural(e, 'erro', 'erros')}${w ? ` e ${plural(w, 'aviso', 'avisos')}` : ''}: corrija antes de treinar` };
  if (w) return { kind: 'warn', icon: '!', text: `sem erros, mas com ${plural(w, 'aviso', 'avisos')}` };
  return { kind: 'ok', icon: '✓', text: 'sem erros nem avisos' };
}

function card(report, id) {
  const about = descriptions(report.text);
  const v = verdict(report);
  const findings = (list, kind, title, icon) =>
    list.length
      ? el(
          'div',
          { class: `ce-findings ce-${kind}` },
          el('h4', { text: `${title} (${list.length})` }),
          el(
            'ul',
            {},
            list.map((f) =>
              el(
                'li',
                {},
                el('span', { class: `ce-icon ce-icon-${kind}`, 'aria-hidden': 'true', text: icon }),
                el('code', { text: f.check }),
                about.has(f.check) ? ` — ${about.get(f.check)}` : '',
                el('p', { class: 'ce-message', text: f.message }),
              ),
            ),
          ),
        )
      : null;
  const pre = el('pre', { class: 'ce-text', id: `${id}-text`, hidden: true, tabindex: 0 });
  pre.textContent = report.text;
  const toggle = el('button', {
    type: 'button',
    'aria-expanded': 'false',
    'aria-controls': `${id}-text`,
    text: 'ver como texto',
    onclick: () => {
      pre.hidden = !pre.hidden;
      toggle.setAttribute('aria-expanded', String(!pre.hidden));
      toggle.textContent = pre.hidden ? 'ver como texto' : 'esconder o texto';
    },
  });
  return el(
    'article',
    { class: `ce-card ce-verdict-${v.kind}`, 'aria-labelledby': `${id}-title`, dataset: { env: report.env_id, verdict: v.kind } },
    el('h3', { id: `${id}-title` }, el('code', { text: report.env_id })),
    el('p', { class: 'ce-verdict' }, el('span', { class: `ce-icon ce-icon-${v.kind}`, 'aria-hidden': 'true', text: v.icon }), v.text),
    findings(report.errors, 'error', 'Erros', '✗'),
    findings(report.warnings, 'warn', 'Avisos', '!'),
    el(
      'details',
      // Open where the cards stand side by side; on a phone the lists would bury the second card.
      { class: 'ce-passed', open: wideScreen() },
      el('summary', { text: `${fmt.int(report.passed.length)} verificações passaram` }),
      el(
        'ul',
        {},
        report.passed.map((code) =>
          el('li', {}, el('span', { class: 'ce-icon ce-icon-ok', 'aria-hidden': 'true', text: '✓' }), el('code', { text: code }), about.has(code) ? ` — ${about.get(code)}` : ''),
        ),
      ),
    ),
    el('div', { class: 'ce-actions' }, toggle),
    pre,
  );
}

function errorCard(id, error) {
  return el(
    'article',
    { class: 'ce-card', dataset: { env: id } },
    el('h3', {}, el('code', { text: id })),
    el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível verificar: ')),
  );
}
