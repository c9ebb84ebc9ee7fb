// "Ver o agente": one episode of a policy, played back at the env's real speed (its `dt`: 50
// steps a second for CartPole, 10 for the robots), pausable, with a slider over its steps, the
// return so far and why it ended. The episode comes from the server, either played on request
// (GET /api/jobs/{id}/episode, from any seed and any checkpoint) or recorded in an evaluation.
// Optionally, "Baixar vídeo" records the canvas as it plays (WebM, with MediaRecorder).

import { EnvView } from './robot.js';
import { dec, describeAction, stepSeconds } from './env-layout.js';
import { el, errorContent, fmt, playLabel } from './ui.js';

const SPEEDS = [
  { value: 0.25, text: '¼×' },
  { value: 0.5, text: '½×' },
  { value: 1, text: '1× (tempo real)' },
  { value: 2, text: '2×' },
];

let players = 0;

/** Whether this browser can record a canvas as a video. */
const canRecord = () => typeof MediaRecorder !== 'undefined' && typeof HTMLCanvasElement.prototype.captureStream === 'function';

export class Player {
  /**
   * @param {HTMLElement} parent
   * @param {object} o `env` (its GET /api/envs entry); `title`; and where episodes come from:
   *   `load(seed, numTimesteps)` (a promise of an episode, for a job's policy: then the student
   *   picks the seed and, with `sources()` (a promise of `[{num_timesteps, label}]`), the checkpoint),
   *   or `episodes` (`[{label, episode}]`, recorded ones to choose from).
   */
  constructor(parent, { env, title = 'Ver o agente', load = null, sources = null, episodes = null, seed = 0 }) {
    this.env = env;
    this.load = load;
    this.uid = `pl${players++}`;
    this.episode = null;
    this.k = 0;
    this.playing = false;
    this.speed = 1;
    this.timer = 0;
    this.recorder = null;
    this.build(parent, title, { sources, episodes, seed });
  }

  build(parent, title, { sources, episodes, seed }) {
    const id = (name) => `${this.uid}-${name}`;
    const figure = el('div', { class: 'player-figure' });
    this.view = new EnvView(figure, { env: this.env });
    this.view.caption.textContent = 'Escolha um episódio e aperte ▶.';
    this.playButton = el('button', { type: 'button', class: 'primary', dataset: { action: 'watch' }, onclick: () => this.toggle() }, playLabel(false, 'Ver o agente'));
    this.slider = el('input', { type: 'range', id: id('step'), min: 0, max: 0, step: 1, value: 0, disabled: true, 'aria-label': 'Passo do episódio' });
    this.slider.addEventListener('input', () => {
      this.pause();
      this.seek(Number(this.slider.value));
    });
    this.stepText = el('output', { for: id('step'), class: 'player-step' });
    this.readout = el('p', { class: 'player-readout', 'aria-live': 'polite' });
    this.ending = el('p', { class: 'player-ending', hidden: true });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.speedSelect = el(
      'select',
      { id: id('speed'), 'aria-label': 'Velocidade' },
      SPEEDS.map((s) => el('option', { value: s.value, text: s.text, selected: s.value === 1 })),
    );
    this.speedSelect.addEventListener('change', () => {
      this.speed = Number(this.speedSelect.value);
      if (this.playing) this.play();
    });

    const choose = [];
    if (this.load) {
      this.seedInput = el('input', { type: 'number', id: id('seed'), min: 0, step: 1, value: seed, inputmode: 'numeric' });
      this.loadButton = el('button', { type: 'button', dataset: { action: 'load-episode' }, text: 'Jogar este episódio', onclick: () => this.fetch() });
      choose.push(el('div', { class: 'field player-field' }, el('label', { for: id('seed'), text: 'Semente do episódio' }), this.seedInput));
      if (sources) {
        this.sourceSelect = el('select', { id: id('source') });
        choose.push(el('div', { class: 'field player-field' }, el('label', { for: id('source'), text: 'Política' }), this.sourceSelect));
        sources()
          .then((list) => this.sourceSelect.replaceChildren(...list.map((s) => el('option', { value: s.num_timesteps ?? '', text: s.label }))))
          .catch((error) => this.showError(error));
      }
      choose.push(this.loadButton);
    } else if (episodes?.length) {
      this.episodeSelect = el('select', { id: id('episode') }, episodes.map((e, i) => el('option', { value: i, text: e.label })));
      this.episodeSelect.addEventListener('change', () => this.set(episodes[Number(this.episodeSelect.value)].episode));
      choose.push(el('div', { class: 'field player-field' }, el('label', { for: id('episode'), text: 'Episódio' }), this.episodeSelect));
    }
    this.videoButton = canRecord()
      ? el('button', { type: 'button', dataset: { action: 'video' }, text: 'Baixar vídeo (WebM)', disabled: true, onclick: () => this.record() })
      : null;
    this.element = el(
      'section',
      { class: 'player', 'aria-label': title, dataset: { step: 0, length: 0, playing: 'false' } },
      el('h3', { class: 'player-title', text: title }),
      figure,
      el('div', { class: 'player-controls' }, this.playButton, this.slider, this.stepText),
      this.readout,
      this.ending,
      el('div', { class: 'player-choose' }, choose, el('div', { class: 'field player-field' }, el('label', { for: id('speed'), text: 'Velocidade' }), this.speedSelect), this.videoButton),
      this.error,
    );
    parent.append(this.element);
    if (episodes?.length) this.set(episodes[0].episode);
  }

  showError(error) {
    this.error.replaceChildren(...errorContent(error));
    this.error.hidden = false;
  }

  /** Asks the server for the episode of the chosen seed (and checkpoint); `autoplay` plays it. */
  async fetch({ autoplay = false } = {}) {
    if (!this.load) return;
    const seed = Number(this.seedInput.value);
    if (!Number.isInteger(seed) || seed < 0) {
      this.showError(new Error('A semente é um inteiro a partir de 0.'));
      return;
    }
    const source = this.sourceSelect?.value;
    this.pause();
    this.loadButton.disabled = true;
    this.error.hidden = true;
    this.readout.textContent = `Jogando o episódio da semente ${seed} no servidor…`;
    try {
      this.set(await this.load(seed, source ? Number(source) : undefined));
      if (autoplay) this.play();
    } catch (error) {
      this.readout.textContent = '';
      this.showError(error);
    } finally {
      this.loadButton.disabled = false;
    }
  }

  /** Shows `episode` (`{seed, return, success, states, actions, rewards, end_reason, num_timesteps?}`) at its first step. */
  set(episode) {
    this.pause();
    this.episode = episode;
    const rewards = episode.rewards ?? [];
    this.returns = [0];
    for (const r of rewards) this.returns.push(this.returns[this.returns.length - 1] + r);
    this.length = episode.states.length - 1;
    this.slider.max = String(this.length);
    this.slider.disabled = this.length === 0;
    this.element.dataset.length = String(this.length);
    this.element.dataset.seed = String(episode.seed);
    this.element.dataset.ended = 'false';
    if (this.videoButton) this.videoButton.disabled = false;
    this.seek(0);
  }

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  /** Plays from the current step (from the start when at the end), at the env's pace × speed. */
  play() {
    if (!this.episode) {
      this.fetch({ autoplay: true });
      return;
    }
    window.clearTimeout(this.timer);
    if (this.k >= this.length) this.seek(0);
    this.playing = true;
    this.element.dataset.playing = 'true';
    this.playButton.replaceChildren(...playLabel(true, 'Ver o agente'));
    const stepMs = (1000 * stepSeconds(this.env)) / this.speed;
    const start = performance.now();
    const from = this.k;
    const tick = () => {
      if (!this.playing) return;
      const k = Math.min(this.length, from + Math.floor((performance.now() - start) / stepMs));
      if (k !== this.k) this.seek(k);
      if (k >= this.length) {
        this.element.dataset.ended = 'true';
        this.pause();
        return;
      }
      this.timer = window.setTimeout(tick, Math.max(4, stepMs / 2));
    };
    this.timer = window.setTimeout(tick, stepMs);
  }

  pause() {
    window.clearTimeout(this.timer);
    this.playing = false;
    this.element.dataset.playing = 'false';
    this.playButton.replaceChildren(...playLabel(false, this.k >= this.length && this.episode ? 'Ver de novo' : 'Ver o agente'));
    if (this.recorder && this.recorder.state === 'recording') this.recorder.stop();
  }

  /** Shows step `k`. */
  seek(k) {
    const e = this.episode;
    this.k = k;
    this.slider.value = String(k);
    this.element.dataset.step = String(k);
    const who = Number.isFinite(e.num_timesteps) ? `Agente com ${fmt.int(e.num_timesteps)} passos de treino` : 'Agente';
    const caption = `${who} · semente ${e.seed} · passo ${fmt.int(k)} de ${fmt.int(this.length)} · retorno ${dec(this.returns[k] ?? NaN, 3)}`;
    this.view.showStep(e.states, k, caption);
    this.stepText.textContent = `passo ${fmt.int(k)} de ${fmt.int(this.length)}`;
    const action = k > 0 ? e.actions?.[k - 1] : null;
    this.readout.textContent =
      k === 0
        ? `Início do episódio (semente ${e.seed}). Retorno do episódio inteiro: ${dec(e.return, 3)} em ${fmt.int(this.length)} passos.`
        : `Ação: ${describeAction(action, this.env)} · recompensa ${dec(e.rewards?.[k - 1] ?? NaN, 4)} · retorno até aqui ${dec(this.returns[k], 3)}`;
    const over = k >= this.length;
    this.ending.hidden = !over;
    this.ending.textContent = over ? `Fim do episódio: ${e.end_reason ?? 'terminou'}. Retorno: ${dec(e.return, 3)}.` : '';
    this.ending.classList.toggle('good', over && e.success === true);
  }

  /** Records the episode from its start as it plays, then downloads it. */
  record() {
    if (!this.episode || this.recorder?.state === 'recording') return;
    const stream = this.view.canvas.captureStream(30);
    const type = MediaRecorder.isTypeSupported('video/webm;codecs=vp9') ? 'video/webm;codecs=vp9' : 'video/webm';
    const chunks = [];
    this.recorder = new MediaRecorder(stream, { mimeType: type });
    this.recorder.addEventListener('dataavailable', (e) => e.data.size && chunks.push(e.data));
    this.recorder.addEventListener('stop', () => {
      const url = URL.createObjectURL(new Blob(chunks, { type: 'video/webm' }));
      const a = el('a', { href: url, download: `reforco-${this.env.id}-semente-${this.episode.seed}.webm` });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
      this.videoButton.textContent = 'Baixar vídeo (WebM)';
    });
    this.videoButton.textContent = 'Gravando…';
    this.seek(0);
    this.recorder.start();
    this.play();
  }
}

/** The policies of a job to choose from: its final model (when saved) and every checkpoint. */
export async function policySources(api, job) {
  const { checkpoints } = await api(`/api/jobs/${job.id}/checkpoints`);
  const list = [{ num_timesteps: null, label: 'a mais nova (o modelo salvo)' }];
  for (const c of [...checkpoints].reverse()) list.push({ num_timesteps: c.num_timesteps, label: `checkpoint de ${fmt.int(c.num_timesteps)} passos` });
  return list;
}

/**
 * `load` for a Player of job `id`: an episode of its policy from the server. Right after a job
 * ends its model may take a moment to be registered: a missing model is asked for again, briefly.
 */
export const jobEpisodes = (api, id) => async (seed, numTimesteps) => {
  const path = `/api/jobs/${id}/episode?seed=${seed}${Number.isFinite(numTimesteps) ? `&num_timesteps=${numTimesteps}` : ''}`;
  for (let attempt = 0; ; attempt += 1) {
    try {
      return await api(path);
    } catch (error) {
      if (error.code !== 'model_not_found' || attempt >= 6) throw error;
      await new Promise((resolve) => setTimeout(resolve, 250 * (attempt + 1)));
    }
  }
};
