// The lesson's upload widget: the `.zip` that Stable-Baselines3's `model.save()` wrote on the
// student's machine, sent as is; the server reads it (without running any of its code), checks it
// is a PPO MlpPolicy of an env it hosts, and evaluates it on episodes the student never saw.
// Mounted on `<div class="widget upload" data-widget="upload">` (src/course/widget.rs).

import { api, envCatalog, withQuery } from './api.js';
import { evaluationFacts, factList } from './evaluation-view.js';
import { field, FormErrors, submitting } from './form.js';
import { el, errorContent, fmt } from './ui.js';

let mounted = 0;

export async function mount(root) {
  const uid = `up${mounted}`;
  mounted += 1;
  const envs = await envCatalog().catch(() => []);
  const file = field({
    id: `${uid}-file`, label: 'O arquivo do modelo (.zip)', type: 'file', accept: '.zip,application/zip', required: true,
    help: 'O que model.save("ppo_cartpole") gravou: ppo_cartpole.zip.',
  });
  const env = field({
    id: `${uid}-env`, label: 'Ambiente', tag: 'select',
    help: 'O servidor descobre pelo tamanho das observações e das ações; escolha só se ele errar.',
  });
  env.input.append(el('option', { value: '', text: 'descobrir pelo modelo' }), envs.map((e) => el('option', { value: e.id, text: e.id })));
  const errors = new FormErrors({ env, name: file, file });
  const result = el('div', { class: 'upload-result', hidden: true });
  const past = el('div', { class: 'upload-list' });
  const form = el(
    'form',
    { class: 'upload-form', novalidate: true, 'aria-label': 'Enviar um modelo do Stable-Baselines3' },
    el('div', { class: 'upload-fields' }, file.node, env.node),
    errors.general,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Enviar e avaliar' })),
  );

  const reload = async () => {
    try {
      const { uploads } = await api('/api/uploads');
      past.replaceChildren(uploads.length ? uploadTable(uploads) : '');
    } catch (error) {
      past.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível listar os seus envios: ')));
    }
  };

  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const chosen = file.input.files?.[0];
    if (!chosen) {
      errors.clear();
      file.error.textContent = 'Escolha o arquivo .zip do modelo.';
      file.error.hidden = false;
      file.input.setAttribute('aria-invalid', 'true');
      file.input.focus();
      return;
    }
    result.hidden = true;
    const answer = await submitting(form, errors, 'Enviando e avaliando…', () =>
      api(withQuery('/api/uploads', { env: env.input.value || undefined, name: chosen.name }), { method: 'POST', raw: chosen, contentType: 'application/zip' }),
    );
    if (!answer) return;
    showResult(result, answer, envs.find((x) => x.id === answer.upload.env_id));
    root.dataset.started = 'true';
    await reload();
  });

  root.replaceChildren(form, result, past);
  await reload();
}

/** Where the mean stands against the env's "solved" line, when it has one (`info`: its GET /api/envs entry). */
function solvedNote(r, info) {
  const threshold = info?.reward_threshold;
  if (!Number.isFinite(threshold) || !Number.isFinite(r.mean_reward)) return null;
  const solved = r.mean_reward >= threshold;
  return el(
    'p',
    { class: solved ? 'good' : '' },
    `O ${info.id} conta como resolvido com retorno médio ≥ ${fmt.num(threshold)}: `,
    solved ? 'este modelo resolve o ambiente ✓.' : `este modelo ainda não resolve (faltam ${fmt.num(threshold - r.mean_reward)}). Treine mais passos e envie de novo.`,
  );
}

function showResult(node, { upload, heldout }, info) {
  const r = heldout.result ?? {};
  node.replaceChildren(
    el('h3', { text: `${upload.file_name}: um PPO de ${upload.env_id}${upload.sb3_version ? `, SB3 ${upload.sb3_version}` : ''}` }),
    el('p', { text: `Avaliado pelo servidor em ${fmt.int(heldout.n_episodes)} episódios que você nunca viu (sementes só do servidor), com a política determinística.` }),
    factList(evaluationFacts(r, heldout.baseline ?? null)),
    solvedNote(r, info),
    el('p', { class: 'upload-next' }, 'O checklist já conta este resultado: ', el('a', { href: '/progresso', text: 'veja o seu progresso' }), '.'),
  );
  node.hidden = false;
}

function uploadTable(uploads) {
  return el(
    'details',
    { class: 'upload-history', open: uploads.length <= 3 },
    el('summary', { text: `Os seus envios (${uploads.length})` }),
    el(
      'div',
      { class: 'table-wrap' },
      el(
        'table',
        { class: 'jobs-table' },
        el('thead', {}, el('tr', {}, ['Arquivo', 'Ambiente', 'SB3', 'Tamanho', 'Enviado'].map((h) => el('th', { scope: 'col', text: h })))),
        el(
          'tbody',
          {},
          uploads.map((u) =>
            el(
              'tr',
              {},
              el('th', { scope: 'row', class: 'upload-name', text: u.file_name }),
              el('td', { text: u.env_id }),
              el('td', { text: u.sb3_version ?? '—' }),
              el('td', { class: 'num', text: fmt.bytes(u.size_bytes) }),
              el('td', { text: fmt.date(u.created_ms) }),
            ),
          ),
        ),
      ),
    ),
  );
}
