// The view of one training run — the episode-return chart, the small charts of the update's
// metrics, the env played live by the current policy while it trains, and "Ver o agente" once it
// has a saved model — fed by a job's events. Shared by the lesson playground and the job page.

import { api } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { EnvView } from './robot.js';
import { followJob, loadMetrics } from './live.js';
import { jobEpisodes, Player, policySources } from './player.js';
import { el, isActive, wideScreen } from './ui.js';

/** SB3's logger keys shown as small charts, with what each tells. */
export const METRIC_CHARTS = [
  { key: 'train/loss', title: 'Perda total', help: 'train/loss: política + vf_coef × valor − ent_coef × entropia.' },
  { key: 'train/value_loss', title: 'Perda do valor', help: 'train/value_loss: erro da função de valor V(s) contra os retornos.' },
  { key: 'train/policy_gradient_loss', title: 'Perda da política', help: 'train/policy_gradient_loss: o objetivo cortado do PPO, com sinal trocado.' },
  { key: 'train/entropy_loss', title: 'Entropia', help: 'train/entropy_loss: menos a entropia; sobe rumo a 0 quando a política fica decidida.' },
  { key: 'train/approx_kl', title: 'KL aproximada', help: 'train/approx_kl: quanto a política mudou na atualização; picos indicam passos grandes.' },
  { key: 'train/clip_fraction', title: 'Fração cortada', help: 'train/clip_fraction: parte das amostras com a razão fora de [1 − ε, 1 + ε].' },
  { key: 'train/explained_variance', title: 'Variância explicada', help: 'train/explained_variance: quanto da variação do retorno o crítico V(s) explica; 1 é perfeito.' },
  { key: 'rollout/ep_len_mean', title: 'Duração dos episódios', help: 'rollout/ep_len_mean: a média de passos dos últimos 100 episódios de treino.' },
  { key: 'time/fps', title: 'Passos por segundo', help: 'time/fps: a velocidade do treino.' },
];

export const ALL_CONTROLS = ['hyperparameters', 'reward', 'losses', 'robot'];

const EMPTY_REWARD = 'Aperte Treinar: cada episódio terminado vira um ponto.';
const EMPTY_METRIC = 'Chega a cada atualização.';

/** The reward chart's series of the evaluations during training (SB3's EvalCallback, `eval/mean_reward`). */
const EVAL_SERIES = 'eval';

/** Statuses after which a job has a policy to watch. */
const WATCHABLE = ['finished', 'stopped', 'interrupted'];

export class TrainingView {
  /** `env`: its GET /api/envs entry; `controls`: which of 'reward', 'losses', 'robot' to show. */
  constructor(parent, { env, controls = ALL_CONTROLS }) {
    this.envInfo = env;
    const show = new Set(controls);
    this.element = el('div', { class: 'training' });
    parent.append(this.element);
    const main = el('div', { class: 'training-main' });
    this.main = main;
    this.element.append(main);
    if (show.has('reward')) {
      this.reward = new LineChart(main, {
        title: 'Retorno por episódio',
        help: 'Cada episódio de treino (claro), suavizado (forte) e a média dos últimos 100 (tracejada, o rollout/ep_rew_mean do SB3); com avaliações durante o treino, a média de cada uma, sem exploração (eval/mean_reward).',
        yLabel: 'retorno',
        xName: 'passo',
        smoothing: 0.6,
        height: 280,
        className: 'reward-chart',
        emptyText: EMPTY_REWARD,
      });
      this.reward.addSeries('return', { label: 'Retorno', smooth: true, color: PALETTE[0] });
      this.reward.addSeries('mean100', { label: 'Média (100 episódios)', movingAverageOf: 'return', window: 100, dash: true, color: PALETTE[1] });
    }
    if (show.has('robot')) this.env = new EnvView(main, { env });
    // Where "Ver o agente" goes once the job has a model (in the live view's place).
    this.agent = el('div', { class: 'training-agent', hidden: true });
    main.append(this.agent);
    this.player = null;
    this.metrics = [];
    if (show.has('losses')) {
      const grid = el('div', { class: 'metric-grid' });
      this.element.append(
        el(
          'details',
          { class: 'metric-details', open: wideScreen() },
          el('summary', { text: `Métricas de cada atualização (${METRIC_CHARTS.length} gráficos)` }),
          grid,
        ),
      );
      this.metrics = METRIC_CHARTS.map((m) => {
        const chart = new LineChart(grid, {
          title: m.title,
          help: m.help,
          height: 170,
          className: 'metric-chart',
          emptyText: EMPTY_METRIC,
        });
        chart.element.dataset.key = m.key;
        chart.addSeries('value', { label: m.title, color: PALETTE[0] });
        return { key: m.key, chart };
      });
    }
    this.watcher = null;
  }

  setEnv(env) {
    this.envInfo = env;
    this.env?.setEnv(env);
  }

  reset() {
    // Only a job that evaluates during training has the evaluations' series (and its legend entry).
    this.reward?.removeSeries(EVAL_SERIES);
    if (this.reward) this.reward.emptyText = EMPTY_REWARD;
    for (const m of this.metrics) m.chart.emptyText = EMPTY_METRIC;
    this.reward?.clear();
    for (const m of this.metrics) m.chart.clear();
    this.env?.reset();
  }

  /** Frames exist only while a job trains; afterwards the panel is "Ver o agente". */
  showEnv(shown) {
    if (this.env) this.env.element.hidden = !shown;
    this.agent.hidden = true;
    this.main.classList.toggle('without-env', !shown || !this.env);
  }

  /**
   * "Ver o agente" for `job` once it has a model: an episode of its policy from `seed` (by
   * default the live view's last one), played at once with `autoplay`, in the live view's place.
   */
  showAgent(job, { autoplay = false, seed = this.lastSeed ?? 0 } = {}) {
    if (!WATCHABLE.includes(job.status)) return;
    if (this.env) this.env.element.hidden = true;
    this.main.classList.remove('without-env');
    this.agent.replaceChildren();
    this.agent.hidden = false;
    this.player = new Player(this.agent, {
      env: this.envInfo,
      title: job.status === 'finished' ? 'Ver o agente treinado' : 'Ver o agente (até onde treinou)',
      load: jobEpisodes(api, job.id),
      sources: () => policySources(api, job),
      seed,
    });
    this.player.fetch({ autoplay });
  }

  /** One job event; the ones a view does not draw are ignored. */
  handle(event) {
    switch (event.type) {
      case 'progress': {
        const x = event.record['time/total_timesteps'];
        for (const m of this.metrics) {
          const y = event.record[m.key];
          if (y !== undefined) m.chart.push('value', x, y);
        }
        const evaluated = event.record['eval/mean_reward'];
        if (evaluated !== undefined && this.reward) {
          this.reward.addSeries(EVAL_SERIES, { label: 'Avaliação (média, sem exploração)', color: PALETTE[2] });
          this.reward.push(EVAL_SERIES, x, evaluated);
        }
        break;
      }
      case 'episode':
        this.reward?.push('return', event.num_timesteps, event.return);
        break;
      case 'frame':
        this.lastSeed = event.seed;
        this.env?.push(event);
        break;
      case 'resumed':
        this.reward?.truncateAfter(event.num_timesteps);
        for (const m of this.metrics) m.chart.truncateAfter(event.num_timesteps);
        break;
      default:
    }
  }

  /**
   * Shows `job`: live over the websocket while it is queued or running (or when `live`, e.g. just
   * after a resume, which the stored row may not show yet), else its stored metrics in full.
   * Every event also goes to `onEvent`. Stops watching the previous job.
   */
  watch(job, { onEvent = () => {}, onConnection = () => {}, live = isActive(job.status) } = {}) {
    this.stop();
    this.showEnv(live);
    if (live) {
      this.watcher = followJob(job.id, {
        onReset: () => this.reset(),
        onEvent: (e) => {
          this.handle(e);
          onEvent(e);
          // Training is over: the final policy plays its episode to the end, instead of the
          // live view freezing mid-episode.
          if (e.type === 'status' && WATCHABLE.includes(e.status)) this.showAgent({ ...job, status: e.status }, { autoplay: true });
        },
        onConnection,
      });
      return;
    }
    this.showAgent(job);
    let stopped = false;
    this.watcher = { close: () => (stopped = true) };
    this.reset();
    // A stored run with no finished episode says so, instead of asking for Treinar.
    if (this.reward) {
      this.reward.emptyText = 'Nenhum episódio de treino terminou antes de o treino parar.';
      this.reward.schedule();
    }
    for (const m of this.metrics) {
      m.chart.emptyText = 'O treino parou antes da primeira atualização.';
      m.chart.schedule();
    }
    const each = (events) => events.forEach((e) => !stopped && (this.handle(e), onEvent(e)));
    loadMetrics(job.id, {
      onProgress: (rows) => each(rows.map((r) => ({ type: 'progress', record: r.record }))),
      onEpisodes: this.reward ? each : null,
    }).catch((error) => onConnection('error', error));
  }

  stop() {
    this.watcher?.close();
    this.watcher = null;
  }
}
