// The lesson playground: pick an env, a preset and hyperparameters, press Treinar, watch PPO
// learn. Mounted on `<div class="widget playground" data-env data-preset data-total-timesteps
// data-controls>` placeholders (see src/course/widget.rs); with `data-stop-at-reward
// data-n-eval-episodes data-eval-freq data-stop-when-solved`, also "Parar quando resolver" (SB3's
// EvalCallback with StopTrainingOnRewardThreshold).

import { api, ApiError, envCatalog, myJobs, widgetId } from './api.js';
import { connectionNote, el, errorContent, fmt, isActive, perFrame, statusSentence, PRESET_LABELS } from './ui.js';
import { ALL_CONTROLS, TrainingView } from './training.js';

/** PpoConfig's `Schedule` fields: a number, or `{"linear": initial}` decaying to 0. */
const SCHEDULES = new Set(['learning_rate', 'clip_range']);

const asSchedule = (v) => (v && typeof v === 'object' && 'linear' in v ? { mode: 'linear', value: v.linear } : { mode: 'constant', value: v });

/** The jobs API's fields of "Parar quando resolver"; the server's errors about them go to its checkbox. */
const STOP_FIELDS = ['stop_at_reward', 'n_eval_episodes', 'eval_freq'];

/** The block's "Parar quando resolver" (the API's values and whether it starts ticked), or null. */
function stopOffer(data) {
  if (data.stopAtReward === undefined) return null;
  return {
    stop_at_reward: Number(data.stopAtReward),
    n_eval_episodes: Number(data.nEvalEpisodes),
    eval_freq: Number(data.evalFreq),
    checked: data.stopWhenSolved === 'true',
  };
}

let mounted = 0;

export async function mount(root) {
  const envs = await envCatalog();
  const playground = new Playground(root, envs, `pg${mounted++}`);
  await playground.restore();
}

class Playground {
  constructor(root, envs, uid) {
    this.root = root;
    this.envs = envs;
    this.widget = widgetId(root);
    this.uid = uid;
    this.job = null;
    this.stopOffer = stopOffer(root.dataset);
    this.controls = new Set((root.dataset.controls || ALL_CONTROLS.join(' ')).split(/\s+/).filter(Boolean));
    this.fields = new Map();
    this.errors = new Map();
    // Progress arrives many times a second; the status line follows at most once a frame.
    this.renderSoon = perFrame(() => this.render());
    this.build();
    this.setEnv(this.envs.some((e) => e.id === root.dataset.env) ? root.dataset.env : this.envs[0].id, root.dataset.preset || 'course');
  }

  get env() {
    return this.envs.find((e) => e.id === this.envSelect.value);
  }

  get preset() {
    return this.env.presets[this.presetSelect.value];
  }

  build() {
    const id = (name) => `${this.uid}-${name}`;
    this.envSelect = el(
      'select',
      { id: id('env'), name: 'env', 'aria-describedby': `${id('env')}-error` },
      this.envs.map((e) => el('option', { value: e.id, text: e.id })),
    );
    this.presetSelect = el(
      'select',
      { id: id('preset'), name: 'preset', 'aria-describedby': `${id('preset')}-error` },
      Object.entries(PRESET_LABELS).map(([value, text]) => el('option', { value, text })),
    );
    this.timesteps = el('input', {
      id: id('total_timesteps'),
      name: 'total_timesteps',
      type: 'number',
      min: 1,
      step: 1,
      inputmode: 'numeric',
      value: this.root.dataset.totalTimesteps,
      'aria-describedby': `${id('total_timesteps')}-help ${id('total_timesteps')}-error`,
    });
    if (this.stopOffer) {
      this.stopCheck = el('input', {
        id: id('stop_when_solved'),
        name: 'stop_when_solved',
        type: 'checkbox',
        checked: this.stopOffer.checked,
        'aria-describedby': `${id('stop_when_solved')}-help ${id('stop_when_solved')}-error`,
      });
      this.stopHint = el('p', { class: 'field-help', id: `${id('stop_when_solved')}-help` });
    }
    this.envSelect.addEventListener('change', () => this.setEnv(this.envSelect.value, this.presetSelect.value));
    this.presetSelect.addEventListener('change', () => this.fillFromPreset());

    this.description = el('p', { class: 'pg-env-description' });
    this.hyper = el('div', { class: 'pg-fields' });
    this.changedCount = el('span', { class: 'muted' });
    this.trainButton = el('button', { type: 'submit', class: 'primary pg-train', dataset: { action: 'train', start: '' }, text: 'Treinar' });
    this.stopButton = el('button', {
      type: 'button',
      class: 'danger pg-stop',
      dataset: { action: 'stop', stop: '' },
      disabled: true,
      text: 'Parar',
      onclick: () => this.stop(),
    });
    this.status = el('p', { class: 'pg-status status-line', role: 'status', 'aria-live': 'polite', text: 'Pronto para treinar.' });
    this.link = el('a', { class: 'pg-job-link', hidden: true });
    this.progress = el('progress', { class: 'pg-progress', max: 1, value: 0, 'aria-label': 'Progresso do treino', hidden: true });
    this.evalStatus = el('p', { class: 'pg-eval-status', hidden: true });
    this.evaluation = el('p', { class: 'pg-evaluation', hidden: true });
    this.formError = el('p', { class: 'form-error pg-error', role: 'alert', hidden: true });
    this.checkpoints = this.controls.has('checkpoints') ? new CheckpointList((job) => this.resumed(job), (e) => this.showError(e)) : null;

    const form = el(
      'form',
      { class: 'pg-form', novalidate: true, 'aria-label': 'Configuração do treino' },
      el(
        'div',
        { class: 'pg-row' },
        this.field('env', 'Ambiente', this.envSelect),
        this.field('preset', 'Preset', this.presetSelect),
        this.field('total_timesteps', 'Passos de treino (total_timesteps)', this.timesteps, 'Quantos passos de ambiente treinar, somando todas as cópias.'),
        this.stopOffer ? this.stopField() : null,
      ),
      this.description,
      this.controls.has('hyperparameters')
        ? el(
            'details',
            { class: 'pg-hyper' },
            el('summary', {}, 'Hiperparâmetros do PPO ', this.changedCount),
            this.hyper,
            el(
              'div',
              { class: 'pg-hyper-actions' },
              el('button', { type: 'button', text: 'Voltar aos valores do preset', onclick: () => this.fillFromPreset() }),
            ),
          )
        : null,
      el('div', { class: 'pg-actions' }, this.trainButton, this.stopButton, this.status, this.link),
      this.progress,
      this.evalStatus,
      this.evaluation,
      this.formError,
      this.checkpoints?.node,
    );
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.train();
    });
    this.root.replaceChildren(form);
    const live = el('div', { class: 'pg-live' });
    this.root.append(live);
    this.view = new TrainingView(live, { env: this.envs.find((e) => e.id === this.root.dataset.env), controls: [...this.controls] });
  }

  /**
   * A labelled control with its help text and the slot for the server's error about it; `input`
   * is the labelled element when `control` wraps it.
   */
  field(name, label, control, help, input = control) {
    const id = input.id;
    const error = el('p', { class: 'field-error', id: `${id}-error`, hidden: true });
    this.errors.set(name, { error, control: input });
    return el(
      'div',
      { class: 'field', dataset: { field: name } },
      el('label', { for: id, text: label }),
      control,
      help ? el('p', { class: 'field-help', id: `${id}-help`, text: help }) : null,
      error,
    );
  }

  /**
   * "Parar quando resolver": the checkbox and what it does; the server's errors about the
   * evaluation fields show under it.
   */
  stopField() {
    const id = this.stopCheck.id;
    const error = el('p', { class: 'field-error', id: `${id}-error`, hidden: true });
    for (const name of STOP_FIELDS) this.errors.set(name, { error, control: this.stopCheck });
    this.stopNode = el(
      'div',
      { class: 'field pg-stop-field', dataset: { field: 'stop_when_solved' } },
      el('label', { class: 'check', for: id }, this.stopCheck, 'Parar quando resolver'),
      this.stopHint,
      error,
    );
    return this.stopNode;
  }

  /** Whether the next job evaluates during training and stops once solved. */
  get stopWanted() {
    return Boolean(this.stopOffer && !this.stopNode.hidden && this.stopCheck.checked);
  }

  /** A hyperparameter as the form has it (the preset's without the form, or while it is not a number). */
  hyperparameter(name) {
    const text = this.fields.get(name)?.input.value.trim();
    const value = text ? Number(text) : NaN;
    return Number.isFinite(value) ? value : Number(this.preset[name]);
  }

  /**
   * What the checkbox does, with the block's numbers: evaluations are eval_freq × n_envs steps
   * apart, at the end of a rollout (n_steps × n_envs steps), so never closer than one rollout.
   */
  updateStopHint() {
    if (!this.stopOffer) return;
    const { stop_at_reward: goal, n_eval_episodes: episodes, eval_freq: freq } = this.stopOffer;
    const nEnvs = this.hyperparameter('n_envs');
    const every = freq * nEnvs;
    const rollout = this.hyperparameter('n_steps') * nEnvs;
    let when = `a cada eval_freq × n_envs = ${fmt.int(freq)} × n_envs passos`;
    if (Number.isFinite(rollout) && every <= rollout) when = `depois de cada atualização (a cada ${fmt.int(rollout)} passos)`;
    else if (Number.isFinite(every)) when = `a cada ${fmt.int(every)} passos`;
    this.stopHint.textContent = `Avalia o agente ${when} em ${fmt.int(episodes)} episódios sem exploração e para o treino quando a média deles chega a ${fmt.num(goal)}.`;
  }

  setEnv(envId, presetName) {
    // The block's threshold is its env's: another env's returns are on another scale.
    if (this.stopNode) this.stopNode.hidden = envId !== this.root.dataset.env;
    this.envSelect.value = envId;
    this.presetSelect.value = presetName;
    this.description.textContent = this.env.description;
    this.view.setEnv(this.env);
    this.buildHyperparameters();
    this.fillFromPreset();
  }

  buildHyperparameters() {
    if (!this.controls.has('hyperparameters')) return;
    for (const name of this.fields.keys()) this.errors.delete(name);
    this.fields.clear();
    const nodes = this.env.hyperparameters.map((p) => {
      const id = `${this.uid}-hp-${p.name}`;
      const input = el('input', {
        id,
        name: p.name,
        type: 'number',
        step: p.integer ? 1 : 'any',
        min: p.min,
        max: p.max,
        inputmode: p.integer ? 'numeric' : 'decimal',
        'aria-describedby': `${id}-help ${id}-error`,
      });
      let mode = null;
      let control = input;
      if (SCHEDULES.has(p.name)) {
        mode = el(
          'select',
          { 'aria-label': `Como ${p.name} varia durante o treino` },
          el('option', { value: 'constant', text: 'constante' }),
          el('option', { value: 'linear', text: 'linear até 0' }),
        );
        control = el('div', { class: 'schedule' }, input, mode);
      }
      const help = `${p.help} Permitido: ${Number.isFinite(p.max) ? `de ${fmt.num(p.min)} a ${fmt.num(p.max)}` : `a partir de ${fmt.num(p.min)}`}.`;
      const node = this.field(p.name, p.name, control, help, input);
      const update = () => this.markChanged();
      input.addEventListener('input', update);
      mode?.addEventListener('change', update);
      this.fields.set(p.name, { param: p, input, mode, node });
      return node;
    });
    this.hyper.replaceChildren(...nodes);
  }

  /** Puts the preset's values (or `values`, e.g. a past job's) in the form. */
  fillFromPreset(values = this.preset) {
    for (const [name, f] of this.fields) {
      const { mode, value } = asSchedule(values[name]);
      f.input.value = value === null || value === undefined ? '' : String(value);
      if (f.mode) f.mode.value = mode;
    }
    this.markChanged();
  }

  /** The hyperparameters that differ from the preset, as the API wants them (SB3 names). */
  changed() {
    const out = {};
    for (const [name, f] of this.fields) {
      const text = f.input.value.trim();
      if (text === '') continue;
      const value = Number(text);
      const mode = f.mode ? f.mode.value : 'constant';
      const base = asSchedule(this.preset[name]);
      if (value === base.value && mode === base.mode) continue;
      out[name] = SCHEDULES.has(name) && mode === 'linear' ? { linear: value } : value;
    }
    return out;
  }

  markChanged() {
    const changed = this.changed();
    for (const [name, f] of this.fields) f.node.classList.toggle('changed', name in changed);
    const n = Object.keys(changed).length;
    this.changedCount.textContent = n ? `(${n} alterado${n > 1 ? 's' : ''})` : '(valores do preset)';
    this.updateStopHint();
  }

  clearErrors() {
    this.formError.hidden = true;
    for (const { error, control } of this.errors.values()) {
      error.hidden = true;
      error.textContent = '';
      control.removeAttribute('aria-invalid');
    }
  }

  showError(error) {
    const slot = error instanceof ApiError && error.field ? this.errors.get(error.field) : null;
    if (slot) {
      slot.error.replaceChildren(...errorContent(error));
      slot.error.hidden = false;
      slot.control.setAttribute('aria-invalid', 'true');
      slot.control.closest('details')?.setAttribute('open', '');
      slot.control.focus();
      return;
    }
    this.formError.replaceChildren(...errorContent(error));
    this.formError.hidden = false;
  }

  /** Client-side: every field must hold a number. The ranges are the server's to check. */
  checkNumbers() {
    for (const [name, f] of [['total_timesteps', { input: this.timesteps }], ...this.fields]) {
      const text = f.input.value.trim();
      if (text === '' || !Number.isFinite(Number(text))) {
        this.showError(new ApiError(`${name}: escreva um número${text ? ` (“${text}” não é)` : ''}.`, { field: name }));
        return false;
      }
    }
    return true;
  }

  async train() {
    this.clearErrors();
    if (!this.checkNumbers()) return;
    const body = {
      env: this.envSelect.value,
      preset: this.presetSelect.value,
      hyperparameters: this.changed(),
      total_timesteps: Number(this.timesteps.value),
      widget: this.widget ?? undefined,
    };
    if (this.stopWanted) {
      const { stop_at_reward, n_eval_episodes, eval_freq } = this.stopOffer;
      Object.assign(body, { eval_freq, n_eval_episodes, stop_at_reward });
    }
    this.trainButton.disabled = true;
    this.status.textContent = 'Enviando…';
    try {
      const job = await api('/api/jobs', { method: 'POST', body });
      this.attach(job);
    } catch (error) {
      this.trainButton.disabled = false;
      this.status.textContent = 'Não foi possível começar o treino.';
      this.showError(error);
    }
  }

  async stop() {
    if (!this.job) return;
    this.clearErrors();
    this.stopButton.disabled = true;
    this.status.textContent = 'Parando…';
    try {
      // The answer's row may lag the job: its status events say when it has stopped.
      await api(`/api/jobs/${this.job.id}/stop`, { method: 'POST' });
    } catch (error) {
      this.showError(error);
      this.render();
    }
  }

  /** Shows the student's latest job of this playground again, as the server recorded it. */
  async restore() {
    if (!this.widget) return;
    try {
      const [job] = await myJobs({ widget: this.widget, limit: 1 });
      if (!job || this.job) return; // nothing yet, or a new training started meanwhile
      this.setEnv(job.env_id, job.preset in PRESET_LABELS ? job.preset : 'course');
      this.fillFromPreset(job.hyperparameters);
      this.timesteps.value = job.total_timesteps;
      if (this.stopCheck) this.stopCheck.checked = Number.isFinite(job.evaluation?.stop_at_reward);
      this.attach(job);
      if (job.final_evaluation_id) this.showFinalEvaluation(job);
    } catch (error) {
      this.showError(error);
    }
  }

  /** The final evaluation of a job that ended before the page loaded. */
  async showFinalEvaluation(job) {
    const { evaluations } = await api(`/api/jobs/${job.id}/evaluations`);
    const e = evaluations.find((x) => x.id === job.final_evaluation_id);
    if (e && this.job?.id === job.id) this.describeEvaluation(e.result, e.baseline, e.n_eval_episodes);
  }

  describeEvaluation(r, b, n) {
    const success = Number.isFinite(r.success_rate) ? `, sucesso ${fmt.pct(r.success_rate)}` : '';
    const random = b ? ` Ao acaso, nas mesmas sementes: ${fmt.num(b.mean_reward)} ± ${fmt.num(b.std_reward)}.` : '';
    this.evaluation.textContent = `Avaliação final (${n} episódios, sem exploração): retorno ${fmt.num(r.mean_reward)} ± ${fmt.num(r.std_reward)}${success}.${random}`;
    this.evaluation.hidden = false;
  }

  attach(job) {
    this.job = job;
    this.checkpoints?.refresh(job);
    this.root.dataset.jobId = job.id;
    this.root.dataset.started = 'true';
    this.link.href = `/jobs/${job.id}`;
    this.link.textContent = `ver treino #${job.id}`;
    this.link.hidden = false;
    this.evaluation.hidden = true;
    this.lastEval = null;
    this.bestEval = null;
    this.solved = null;
    this.connection = '';
    this.render();
    this.view.watch(job, {
      onEvent: (e) => this.onEvent(e),
      onConnection: (state, detail) => {
        this.connection = connectionNote(state, detail);
        if (state === 'error') this.showError(detail);
        this.render();
      },
    });
  }

  /** A resumed job: watched live again, from its checkpoint on. */
  resumed(job) {
    this.view.watch(job, { live: true, onEvent: (e) => this.onEvent(e) });
    this.job = job;
    this.render();
  }

  onEvent(event) {
    const job = this.job;
    if (event.type === 'checkpoint') this.checkpoints?.refresh(job);
    if (event.type === 'status') {
      job.status = event.status;
      job.queue_position = event.queue_position;
      job.error = event.error ?? null;
      this.checkpoints?.refresh(job);
      if (event.status === 'finished' || event.status === 'stopped') window.dispatchEvent(new CustomEvent('reforco:job-ended'));
      if (event.status === 'finished' && !this.solved && Number.isFinite(job.evaluation?.stop_at_reward)) this.readStopReason(job);
      this.render();
    } else if (event.type === 'progress') {
      // Live progress; a stored run's count is the row's (its saved model's, after a stop).
      if (isActive(job.status)) job.num_timesteps = event.record['time/total_timesteps'];
      const mean = event.record['eval/mean_reward'];
      if (mean !== undefined) {
        this.lastEval = { num_timesteps: event.record['time/total_timesteps'], mean_reward: mean };
        if (!this.bestEval || mean > this.bestEval.mean_reward) this.bestEval = this.lastEval;
      }
      this.renderSoon();
    } else if (event.type === 'solved') {
      this.solved = event;
      this.render();
    } else if (event.type === 'model') {
      // One count of steps: what the saved model trained (a stop counts the rollout under way).
      job.num_timesteps = event.num_timesteps;
      this.render();
    } else if (event.type === 'evaluation' && event.final) {
      this.describeEvaluation(event.result, event.baseline, event.request?.n_eval_episodes ?? event.result.episode_rewards?.length);
    }
  }

  /** Why a finished job ended, where no `solved` message told it (the polling fallback). */
  async readStopReason(job) {
    try {
      const row = await api(`/api/jobs/${job.id}`);
      if (this.job?.id !== job.id) return;
      job.stop_reason = row.stop_reason;
      this.render();
    } catch {
      // The status line keeps saying "Concluído"; nothing else depends on it.
    }
  }

  /** The evaluation that ended `job` early, if one did: the `solved` message, or the stored row. */
  solvedBy(job) {
    if (job.status !== 'finished') return null;
    if (this.solved) return this.solved;
    if (job.stop_reason !== 'reward_threshold') return null;
    return { num_timesteps: job.num_timesteps, mean_reward: this.lastEval?.mean_reward, stop_at_reward: job.evaluation?.stop_at_reward };
  }

  /** Episodes per evaluation of `job`'s evaluations during training. */
  evalEpisodes(job) {
    return job.evaluation?.n_eval_episodes ?? this.stopOffer?.n_eval_episodes;
  }

  /** "Resolvido em 24.064 passos: a média dos 20 episódios de avaliação chegou a 500; …". */
  solvedSentence(job, s) {
    const goal = s.stop_at_reward;
    const episodes = this.evalEpisodes(job);
    const of = Number.isFinite(episodes) ? `dos ${fmt.int(episodes)} episódios de avaliação` : 'da avaliação';
    let reached = `chegou à meta de ${fmt.num(goal)}`;
    if (Number.isFinite(s.mean_reward)) {
      reached = `chegou a ${fmt.num(s.mean_reward)}${s.mean_reward > goal ? `, acima da meta de ${fmt.num(goal)}` : ''}`;
    }
    const early = s.num_timesteps < job.total_timesteps ? `; o treino parou antes dos ${fmt.int(job.total_timesteps)}` : '';
    return `Resolvido em ${fmt.int(s.num_timesteps)} passos: a média ${of} (sem exploração) ${reached}${early}.`;
  }

  /** The latest evaluation during training, while there is no verdict yet. */
  evalSentence(job) {
    const e = this.lastEval;
    const episodes = this.evalEpisodes(job);
    const how = Number.isFinite(episodes) ? `${fmt.int(episodes)} episódios sem exploração` : 'sem exploração';
    const goal = job.evaluation?.stop_at_reward;
    const target = Number.isFinite(goal) ? ` O treino para quando ela chegar a ${fmt.num(goal)}.` : '';
    const best = this.bestEval.mean_reward > e.mean_reward ? ` A melhor até aqui: ${fmt.num(this.bestEval.mean_reward)}, em ${fmt.int(this.bestEval.num_timesteps)} passos.` : '';
    return `Última avaliação, em ${fmt.int(e.num_timesteps)} passos (${how}): média ${fmt.num(e.mean_reward)}.${target}${best}`;
  }

  render() {
    const job = this.job;
    if (!job) return;
    const active = isActive(job.status);
    this.trainButton.disabled = active;
    this.stopButton.disabled = !active;
    const solved = this.solvedBy(job);
    this.status.textContent = solved ? this.solvedSentence(job, solved) : statusSentence(job) + (active ? this.connection : '');
    this.status.dataset.status = job.status;
    if (solved) this.status.dataset.stopReason = 'reward_threshold';
    else delete this.status.dataset.stopReason;
    this.evalStatus.hidden = Boolean(solved) || !this.lastEval;
    if (!this.evalStatus.hidden) this.evalStatus.textContent = this.evalSentence(job);
    this.progress.hidden = false;
    this.progress.max = job.total_timesteps;
    this.progress.value = Math.min(job.num_timesteps || 0, job.total_timesteps);
  }
}

/**
 * The `checkpoints` control: the job's checkpoints (SB3's CheckpointCallback files) as the server
 * lists them, and, once the job is stopped or interrupted, a button that resumes it from the latest.
 */
class CheckpointList {
  constructor(onResumed, onError) {
    this.onResumed = onResumed;
    this.onError = onError;
    this.job = null;
    this.list = el('ol', { class: 'pg-checkpoint-list' });
    this.empty = el('p', { class: 'muted', text: 'Nenhum checkpoint ainda: o treino salva um a cada décimo do total.' });
    this.resume = el('button', { type: 'button', class: 'pg-resume', hidden: true, text: 'Retomar do último checkpoint', onclick: () => this.resumeJob() });
    this.node = el(
      'section',
      { class: 'pg-checkpoints', 'aria-label': 'Checkpoints do treino' },
      el('h3', { text: 'Checkpoints' }),
      this.empty,
      this.list,
      this.resume,
    );
  }

  async refresh(job) {
    this.job = job;
    try {
      const { checkpoints } = await api(`/api/jobs/${job.id}/checkpoints`);
      this.list.replaceChildren(
        ...checkpoints.map((c) => el('li', { text: `${fmt.int(c.num_timesteps)} passos — ${c.path.split('/').pop()}` })),
      );
      this.list.dataset.count = String(checkpoints.length);
      this.empty.hidden = checkpoints.length > 0;
    } catch (error) {
      this.onError(error);
    }
    this.resume.hidden = !['stopped', 'interrupted'].includes(job.status);
  }

  async resumeJob() {
    this.resume.disabled = true;
    try {
      const job = await api(`/api/jobs/${this.job.id}/resume`, { method: 'POST' });
      this.resume.hidden = true;
      this.onResumed(job);
    } catch (error) {
      this.onError(error);
    } finally {
      this.resume.disabled = false;
    }
  }
}
