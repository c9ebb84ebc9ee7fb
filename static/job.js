// The page of one job: where it stands, its curves (live while it trains), stop / resume /
// delete, the model download, evaluations against the random baseline with their trajectories,
// its checkpoints and hyperparameters.

import { api, envCatalog } from './api.js';
import { episodePlayer, evaluationFacts, factList, MAX_TRAJECTORIES, plotTrajectories, trajectoryComparison } from './evaluation-view.js';
import { viewOf } from './env-layout.js';
import { TrainingView } from './training.js';
import { connectionNote, el, errorContent, fmt, isActive, perFrame, presetName, sleep, statusSentence } from './ui.js';

const root = document.getElementById('job-app');
const jobId = Number(root.dataset.jobId);
const STORE_LAG_MS = 600;

const section = (id, title, ...children) =>
  el('section', { class: `job-section job-${id}`, 'aria-labelledby': `${id}-title` }, el('h2', { id: `${id}-title`, text: title }), ...children);

const describeSchedule = (v) => (v && typeof v === 'object' && 'linear' in v ? `linear de ${fmt.num(v.linear)} até 0` : v === null ? '—' : String(v));

class JobPage {
  constructor(job, env) {
    this.job = job;
    this.env = env;
    this.hasModel = false;
    this.connection = '';
    // Progress arrives many times a second; the page follows at most once a frame.
    this.renderSoon = perFrame(() => this.render());
    this.build();
    this.render();
    this.watch();
    this.refreshFiles();
    this.loadEvaluations(true);
  }

  build() {
    this.statusLine = el('p', { class: 'status-line job-status', role: 'status', 'aria-live': 'polite' });
    this.progress = el('progress', { class: 'job-progress', max: 1, value: 0, 'aria-label': 'Progresso do treino' });
    this.facts = el('dl', { class: 'facts' });
    this.stopButton = el('button', { type: 'button', class: 'danger', dataset: { action: 'stop' }, text: 'Parar', onclick: () => this.act('stop') });
    this.resumeButton = el('button', { type: 'button', class: 'primary', dataset: { action: 'resume' }, text: 'Retomar', onclick: () => this.act('resume') });
    this.deleteButton = el('button', { type: 'button', class: 'danger', dataset: { action: 'delete' }, text: 'Excluir', onclick: () => this.remove() });
    this.modelLink = el('a', {
      class: 'button model-link',
      href: `/api/jobs/${jobId}/model`,
      download: '',
      hidden: true,
      text: 'Baixar o modelo (.safetensors)',
    });
    this.modelNote = el('span', { class: 'muted model-note' });
    this.actionError = el('p', { class: 'form-error', role: 'alert', hidden: true });

    const curves = el('div');
    this.view = new TrainingView(curves, { env: this.env });

    this.evalResult = el('div', { class: 'eval-result', hidden: true, 'aria-live': 'polite' });
    this.evalError = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.evalList = el('div');
    this.checkpoints = el('div');

    root.replaceChildren(
      el(
        'section',
        { class: 'job-summary', 'aria-label': 'Situação do treino' },
        this.statusLine,
        this.progress,
        this.facts,
        el('div', { class: 'job-actions' }, this.stopButton, this.resumeButton, this.deleteButton, this.modelLink, this.modelNote),
        this.actionError,
      ),
      section('curves', 'Curvas', curves),
      section(
        'evaluate',
        'Avaliar',
        el('p', {
          text: 'Joga episódios com a política atual, sem treinar, e com um agente que age ao acaso nos mesmos pontos de partida (a semente s, s + 1, …): a diferença é o que o treino ensinou.',
        }),
        this.evalForm(),
        this.evalError,
        this.evalResult,
        el('h3', { text: 'Avaliações deste treino' }),
        this.evalList,
      ),
      section('checkpoints', 'Checkpoints', this.checkpoints),
      section('hyperparameters', 'Hiperparâmetros', this.hyperparameterTable()),
    );
  }

  evalForm() {
    const number = (name, label, value, min, max, help) => {
      const input = el('input', { id: `eval-${name}`, name, type: 'number', min, max, step: 1, value, inputmode: 'numeric', 'aria-describedby': `eval-${name}-help` });
      return el('div', { class: 'field' }, el('label', { for: input.id, text: label }), input, el('p', { class: 'field-help', id: `eval-${name}-help`, text: help }));
    };
    this.evalButton = el('button', { type: 'submit', class: 'primary', dataset: { action: 'evaluate' }, text: 'Avaliar' });
    const form = el(
      'form',
      { class: 'eval-form', novalidate: true, 'aria-label': 'Avaliar a política' },
      number('n_eval_episodes', 'Episódios', 10, 1, 1000, 'de 1 a 1000'),
      number('seed', 'Semente', 0, 0, undefined, 'episódio k: seed + k'),
      el(
        'label',
        { class: 'check' },
        el('input', { type: 'checkbox', name: 'deterministic', checked: true }),
        'Determinística (a ação mais provável, como o evaluate_policy do SB3)',
      ),
      this.evalButton,
    );
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.evaluate(form);
    });
    return form;
  }

  async evaluate(form) {
    const n = Number(form.elements.n_eval_episodes.value);
    const body = {
      n_eval_episodes: n,
      seed: Number(form.elements.seed.value),
      deterministic: form.elements.deterministic.checked,
      n_trajectories: Math.max(0, Math.min(MAX_TRAJECTORIES, Number.isFinite(n) ? n : 0)),
    };
    this.evalError.hidden = true;
    for (const input of form.querySelectorAll('input')) input.removeAttribute('aria-invalid');
    this.evalButton.disabled = true;
    this.evalButton.textContent = 'Avaliando…';
    try {
      const evaluation = await api(`/api/jobs/${jobId}/evaluate`, { method: 'POST', body });
      this.showEvaluation(evaluation);
      this.loadEvaluations(false);
    } catch (error) {
      this.evalError.replaceChildren(...errorContent(error));
      this.evalError.hidden = false;
      const field = error.field && form.elements[error.field];
      if (field) {
        field.setAttribute('aria-invalid', 'true');
        field.focus();
      }
    } finally {
      this.evalButton.disabled = false;
      this.evalButton.textContent = 'Avaliar';
    }
  }

  /** An evaluation from the API, or an `evaluation` event (whose settings are in `request`). */
  showEvaluation(e) {
    const n = e.n_eval_episodes ?? e.request?.n_eval_episodes;
    const seed = e.seed ?? e.request?.seed ?? 0;
    const deterministic = e.deterministic ?? e.request?.deterministic ?? true;
    const r = e.result;
    const b = e.baseline;
    const plots = el('div', { class: 'eval-trajectories' });
    this.evalResult.replaceChildren(
      el(
        'h3',
        {
          text: `${e.final ? 'Avaliação final' : 'Avaliação'} em ${fmt.int(e.num_timesteps)} passos: ${n} episódios, ${deterministic ? 'determinística' : 'amostrando ações'}, sementes ${seed} a ${seed + n - 1}`,
        },
      ),
      factList(evaluationFacts(r, b)),
      plots,
    );
    this.evalResult.hidden = false;
    this.plotTrajectories(plots, r.trajectories ?? [], b?.trajectories ?? []);
  }

  plotTrajectories(parent, policy, random) {
    if (!policy.length) return;
    const columns = [
      { title: 'Política treinada', trajectories: policy },
      { title: 'Ao acaso (mesmas sementes)', trajectories: random },
    ];
    if (viewOf(this.env) === 'robot') {
      trajectoryComparison(parent, this.env, columns);
    } else {
      // CartPole: the policy's episodes only, the cart's position and the pole's angle.
      const grid = el('div', { class: 'eval-plots' });
      parent.append(grid);
      plotTrajectories(grid, this.env, policy);
    }
    episodePlayer(parent, this.env, columns);
  }

  async loadEvaluations(showLatest) {
    try {
      const { evaluations } = await api(`/api/jobs/${jobId}/evaluations`);
      if (!evaluations.length) {
        this.evalList.replaceChildren(el('p', { class: 'muted', text: 'Nenhuma avaliação ainda.' }));
        return;
      }
      const finalId = this.job.final_evaluation_id;
      const rows = evaluations.map((e) =>
        el(
          'tr',
          { dataset: { evaluationId: e.id } },
          el('td', { text: `${fmt.date(e.created_ms)}${e.id === finalId ? ' (final)' : ''}` }),
          el('td', { class: 'num', text: fmt.int(e.num_timesteps) }),
          el('td', { class: 'num hide-narrow', text: String(e.n_eval_episodes) }),
          el('td', { class: 'num', text: `${fmt.num(e.result.mean_reward)} ± ${fmt.num(e.result.std_reward)}` }),
          el('td', { class: 'num', text: Number.isFinite(e.result.success_rate) ? fmt.pct(e.result.success_rate) : '—' }),
          el('td', { class: 'num hide-narrow', text: e.baseline ? fmt.num(e.baseline.mean_reward) : '—' }),
          el('td', {}, el('button', { type: 'button', text: 'Ver', 'aria-label': `Ver a avaliação de ${fmt.date(e.created_ms)}`, onclick: () => this.showEvaluation({ ...e, final: e.id === finalId }) })),
        ),
      );
      this.evalList.replaceChildren(
        el(
          'div',
          { class: 'table-wrap' },
          el(
            'table',
            { class: 'jobs-table evaluations-table' },
            el(
              'thead',
              {},
              el(
                'tr',
                {},
                el('th', { scope: 'col', text: 'Quando' }),
                el('th', { scope: 'col', class: 'num', text: 'Passos' }),
                el('th', { scope: 'col', class: 'num hide-narrow', text: 'Episódios' }),
                el('th', { scope: 'col', class: 'num', text: 'Retorno médio' }),
                el('th', { scope: 'col', class: 'num', text: 'Sucesso' }),
                el('th', { scope: 'col', class: 'num hide-narrow', text: 'Ao acaso' }),
                el('th', { scope: 'col' }, el('span', { class: 'sr-only', text: 'Ações' })),
              ),
            ),
            el('tbody', {}, rows),
          ),
        ),
      );
      if (showLatest && this.evalResult.hidden) {
        const shown = evaluations.find((e) => e.id === finalId) ?? evaluations[0];
        this.showEvaluation({ ...shown, final: shown.id === finalId });
      }
    } catch (error) {
      this.evalList.replaceChildren(el('p', { class: 'form-error', text: `Não foi possível ler as avaliações: ${error.message}` }));
    }
  }

  hyperparameterTable() {
    const hp = this.job.hyperparameters;
    const preset = this.env?.presets?.[this.job.preset] ?? null;
    const known = this.env ? this.env.hyperparameters.map((p) => p.name) : [];
    const names = [...known, ...Object.keys(hp).filter((k) => !known.includes(k))];
    const rows = names.map((name) => {
      const value = describeSchedule(hp[name]);
      const base = preset ? describeSchedule(preset[name]) : '—';
      return el(
        'tr',
        { class: preset && value !== base ? 'changed' : '' },
        el('td', {}, el('code', { text: name })),
        el('td', { text: value }),
        el('td', { text: base }),
      );
    });
    return el(
      'div',
      { class: 'table-wrap' },
      el(
        'table',
        { class: 'jobs-table hp-table' },
        el(
          'thead',
          {},
          el('tr', {}, el('th', { scope: 'col', text: 'Nome (SB3)' }), el('th', { scope: 'col', text: 'Valor' }), el('th', { scope: 'col', text: `Preset ${presetName(this.job.preset)}` })),
        ),
        el('tbody', {}, rows),
      ),
    );
  }

  render() {
    const job = this.job;
    const active = isActive(job.status);
    this.statusLine.textContent = statusSentence(job) + (active ? this.connection : '');
    this.statusLine.dataset.status = job.status;
    this.progress.max = job.total_timesteps;
    this.progress.value = Math.min(job.num_timesteps, job.total_timesteps);
    const ran = job.started_ms ? (job.finished_ms ?? Date.now()) - job.started_ms : NaN;
    const facts = [
      ['Ambiente', job.env_id],
      ['Preset', job.preset ? `${presetName(job.preset)} (${job.preset})` : '—'],
      ['Passos', `${fmt.int(job.num_timesteps)} de ${fmt.int(job.total_timesteps)}`],
      ['Ambientes em paralelo', String(job.n_envs)],
      ['Semente', String(job.seed)],
      ['Criado', fmt.date(job.created_ms)],
      ['Começou', job.started_ms ? fmt.date(job.started_ms) : '—'],
      [active ? 'Rodando há' : 'Duração', job.started_ms ? fmt.duration(ran) : '—'],
      ['Dono', job.owner],
    ];
    this.facts.replaceChildren(...facts.map(([dt, dd]) => el('div', {}, el('dt', { text: dt }), el('dd', { text: dd }))));
    this.stopButton.hidden = !active;
    this.resumeButton.hidden = !(job.status === 'stopped' || job.status === 'interrupted');
    this.deleteButton.hidden = active;
    // The model is saved when a run finishes or is stopped (a `model` event says so live).
    const model = this.hasModel || job.status === 'finished' || job.status === 'stopped';
    this.modelLink.hidden = !model;
    this.modelNote.textContent = model ? '' : 'O modelo é salvo quando o treino termina ou é parado.';
  }

  watch(live = isActive(this.job.status)) {
    this.view.watch(this.job, {
      live,
      onEvent: (e) => this.onEvent(e),
      onConnection: (state, detail) => {
        if (state === 'error') this.showActionError(detail);
        this.connection = connectionNote(state, detail);
        this.render();
      },
    });
  }

  onEvent(e) {
    switch (e.type) {
      case 'status': {
        const changed = e.status !== this.job.status;
        Object.assign(this.job, { status: e.status, queue_position: e.queue_position, error: e.error ?? this.job.error });
        this.render();
        if (changed) this.reload();
        break;
      }
      case 'progress':
        // Live progress; a stored run's count is the row's (its saved model's, after a stop).
        if (isActive(this.job.status)) this.job.num_timesteps = e.record['time/total_timesteps'];
        this.renderSoon();
        break;
      case 'model':
        this.hasModel = true;
        // One count of steps: what the saved model trained.
        this.job.num_timesteps = e.num_timesteps;
        this.render();
        this.refreshFiles();
        break;
      case 'checkpoint':
        this.refreshFiles();
        break;
      case 'evaluation':
        this.showEvaluation(e);
        this.loadEvaluations(false);
        break;
      default:
    }
  }

  /** The job's row again (times, final evaluation), with its files. */
  async reload() {
    try {
      // The store follows the job's events within about 0.25 s; the events stay the authority
      // on the status.
      await sleep(STORE_LAG_MS);
      const row = await api(`/api/jobs/${jobId}`);
      this.job = { ...row, status: this.job.status, queue_position: this.job.queue_position, num_timesteps: Math.max(row.num_timesteps, this.job.num_timesteps) };
      this.render();
      this.refreshFiles();
    } catch (error) {
      this.showActionError(error);
    }
  }

  showActionError(error) {
    this.actionError.replaceChildren(...errorContent(error));
    this.actionError.hidden = false;
  }

  /** Stop or resume. The answer's row may lag the queue: the job's events then say where it stands. */
  async act(action) {
    this.actionError.hidden = true;
    const button = action === 'stop' ? this.stopButton : this.resumeButton;
    button.disabled = true;
    // Before the request: the job's own status event may arrive before the answer does.
    if (action === 'stop') this.statusLine.textContent = 'Parando…';
    try {
      await api(`/api/jobs/${jobId}/${action}`, { method: 'POST' });
      if (action === 'resume') {
        this.job.status = 'queued';
        this.job.queue_position = undefined;
        this.render();
        this.watch(true);
      }
    } catch (error) {
      this.showActionError(error);
      this.render();
    } finally {
      button.disabled = false;
    }
  }

  async remove() {
    if (!window.confirm(`Excluir o treino #${jobId}? O modelo, os checkpoints, as métricas e as avaliações serão apagados.`)) return;
    try {
      await api(`/api/jobs/${jobId}`, { method: 'DELETE' });
      window.location.assign('/jobs');
    } catch (error) {
      this.showActionError(error);
    }
  }

  async refreshFiles() {
    try {
      const { checkpoints } = await api(`/api/jobs/${jobId}/checkpoints`);
      if (!checkpoints.length) {
        this.checkpoints.replaceChildren(el('p', { class: 'muted', text: 'Nenhum checkpoint ainda: eles são salvos ao longo do treino.' }));
        return;
      }
      this.checkpoints.replaceChildren(
        el(
          'div',
          { class: 'table-wrap' },
          el(
            'table',
            { class: 'jobs-table checkpoints-table' },
            el('thead', {}, el('tr', {}, ['Arquivo', 'Passos', 'Criado', 'Tamanho'].map((t) => el('th', { scope: 'col', text: t })))),
            el(
              'tbody',
              {},
              checkpoints.map((c) =>
                el(
                  'tr',
                  {},
                  el('td', {}, el('code', { text: c.path.split('/').pop() })),
                  el('td', { class: 'num', text: fmt.int(c.num_timesteps) }),
                  el('td', { text: fmt.date(c.created_ms) }),
                  el('td', { class: 'num', text: fmt.bytes(c.bytes) }),
                ),
              ),
            ),
          ),
        ),
      );
    } catch (error) {
      this.checkpoints.replaceChildren(el('p', { class: 'form-error', text: `Não foi possível ler os checkpoints: ${error.message}` }));
    }
  }
}

async function main() {
  try {
    const [job, envs] = await Promise.all([api(`/api/jobs/${jobId}`), envCatalog().catch(() => [])]);
    new JobPage(job, envs.find((e) => e.id === job.env_id));
  } catch (error) {
    root.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível abrir o treino: ')));
  }
}

main();
