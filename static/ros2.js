// Part 5 made visible: while a policy drives a LIDAR robot, the three ROS 2 messages of each step —
// /scan (sensor_msgs/msg/LaserScan) and /odom (nav_msgs/msg/Odometry), which the robot publishes,
// and /cmd_vel (geometry_msgs/msg/Twist), which the policy node publishes — as rosbridge's JSON,
// in real time (one message of each per step of the env's dt). Mounted on `<div class="widget
// ros2" data-env>` placeholders; the messages are the server's (src/course/ros2.rs).

import { envCatalog, finishedJobs } from './api.js';
import { el, errorContent, fmt, playLabel, sleep } from './ui.js';
import { EnvView } from './robot.js';
import { dec, stepSeconds } from './env-layout.js';
import { EnvSession, endReason, policyBody, policyOptions, prettyJson, showFrame } from './stepper.js';

/** The pause at the end of an episode before the next one starts. */
const BETWEEN_EPISODES_MS = 1000;

const TOPICS = [
  {
    key: 'scan',
    topic: '/scan',
    type: 'sensor_msgs/msg/LaserScan',
    direction:
      'O robô publica (o driver do LIDAR, uma varredura por passo); o nó da política assina: é a maior parte da observação. null em ranges quer dizer +inf: nada até range_max.',
    comments: { angle_min: 'o raio 0 aponta para trás', ranges: 'm; null = inf' },
  },
  {
    key: 'odom',
    topic: '/odom',
    type: 'nav_msgs/msg/Odometry',
    direction: 'O robô publica (a odometria das rodas); o nó da política assina para saber onde está e a que velocidade anda.',
    comments: { orientation: 'θ como quaternion' },
  },
  {
    key: 'cmd_vel',
    topic: '/cmd_vel',
    type: 'geometry_msgs/msg/Twist',
    direction: (env) => {
      const [v, w] = env.layout.action.components.map((c) => `${dec(c.applied.scale, 3)}·${c.symbol}`);
      return `O nó da política publica (a ação, em m/s e rad/s: linear.x = ${v}, angular.z = ${w}); o robô assina e aplica as velocidades.`;
    },
    comments: {},
  },
];

/**
 * The fields of each message in the order of its .msg definition (the server's JSON comes with
 * its keys sorted alphabetically): a field listed here comes first, in this order.
 */
const FIELD_ORDER = [
  'header', 'stamp', 'sec', 'nanosec', 'frame_id', 'child_frame_id',
  'angle_min', 'angle_max', 'angle_increment', 'time_increment', 'scan_time', 'range_min', 'range_max', 'ranges', 'intensities',
  'pose', 'twist', 'position', 'orientation', 'linear', 'angular', 'covariance', 'x', 'y', 'z', 'w',
];
const rank = (key) => {
  const i = FIELD_ORDER.indexOf(key);
  return i < 0 ? FIELD_ORDER.length : i;
};

/** `msg` with every object's keys in message-definition order. */
function inMessageOrder(msg) {
  if (Array.isArray(msg)) return msg.map(inMessageOrder);
  if (msg === null || typeof msg !== 'object') return msg;
  return Object.fromEntries(
    Object.keys(msg)
      .sort((a, b) => rank(a) - rank(b))
      .map((k) => [k, inMessageOrder(msg[k])]),
  );
}

let mounted = 0;

export async function mount(root) {
  const envId = root.dataset.env;
  const envs = await envCatalog();
  const env = envs.find((e) => e.id === envId);
  if (!env) throw new Error(`o ambiente “${envId}” não existe neste servidor`);
  const widget = new Ros2View(root, env, `ros${mounted++}`);
  await widget.start();
}

class Ros2View {
  constructor(root, env, uid) {
    this.root = root;
    this.env = env;
    this.uid = uid;
    this.session = new EnvSession(env.id, { ros2: true });
    this.view = null;
    this.episode = 0;
    this.playing = false;
    this.loop = null;
    this.build();
    // Nobody watches a hidden tab: pause rather than keep the server stepping.
    document.addEventListener('visibilitychange', () => {
      if (document.hidden && this.playing) this.pause();
    });
  }

  async start() {
    const seed = Math.floor(Math.random() * 1000);
    const [view, jobs] = await Promise.all([this.session.open(seed), finishedJobs(this.env.id)]);
    if (!view.ros2) throw new Error(`${this.env.id} não responde mensagens ROS 2 (é preciso um ambiente com LIDAR)`);
    // The potential field first: it is the one that gets around the obstacles.
    const names = [...this.env.baselines].sort((a, b) => (b === 'potential') - (a === 'potential'));
    this.policySelect.append(...policyOptions(names, jobs));
    this.show(view, true);
    this.root.dataset.sessionId = String(view.id);
    this.announce(`Episódio ${this.episode} pronto. Escolha quem dirige e aperte ▶.`);
  }

  build() {
    const id = (name) => `${this.uid}-${name}`;
    const figure = el('div', { class: 'ros-figure' });
    this.envView = new EnvView(figure, { env: this.env });
    this.policySelect = el('select', { id: id('policy'), name: 'policy' });
    this.policySelect.addEventListener('change', () => this.announce(`Política: ${this.policySelect.selectedOptions[0]?.textContent}.`));
    this.playButton = el('button', { type: 'button', class: 'primary', dataset: { action: 'play', start: '', stop: '' }, onclick: () => this.toggle() }, playLabel(false, 'rodar'));
    this.newButton = el('button', { type: 'button', text: 'novo episódio', dataset: { action: 'new-episode' }, onclick: () => this.newEpisode() });
    this.clock = el('p', { class: 'ros-clock' });
    this.status = el('p', { class: 'ros-status status-line', role: 'status', 'aria-live': 'polite' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });

    this.panels = new Map();
    const [scan, odom, cmdVel] = TOPICS.map((t) => {
      const pre = el('pre', { class: 'ros-json', tabindex: 0, 'aria-label': `Última mensagem de ${t.topic}` });
      const age = el('span', { class: 'ros-age' });
      this.panels.set(t.key, { pre, age, topic: t });
      return el(
        'section',
        { class: `ros-panel ros-${t.key}`, 'aria-labelledby': id(t.key) },
        el('h4', { id: id(t.key) }, el('code', { text: t.topic }), ' — ', el('code', { text: t.type })),
        el('p', { class: 'ros-direction' }, typeof t.direction === 'function' ? t.direction(this.env) : t.direction, ' ', age),
        pre,
      );
    });

    const flow = el(
      'p',
      { class: 'ros-flow' },
      el('strong', { text: 'robô' }),
      ' publica ',
      el('code', { text: '/scan' }),
      ' e ',
      el('code', { text: '/odom' }),
      ' → ',
      el('strong', { text: 'nó da política' }),
      ' publica ',
      el('code', { text: '/cmd_vel' }),
      ' → ',
      el('strong', { text: 'robô' }),
      ` (${fmt.num(1 / stepSeconds(this.env))} vezes por segundo: dt = ${dec(stepSeconds(this.env), 3)} s)`,
    );

    const controls = el(
      'div',
      { class: 'ros-controls' },
      el('div', { class: 'field' }, el('label', { for: id('policy'), text: 'Quem dirige (o nó da política)' }), this.policySelect),
      el('div', { class: 'st-buttons' }, this.playButton, this.newButton),
      this.status,
      this.clock,
      flow,
      this.error,
      // The policy node's own message, beside the policy that publishes it.
      cmdVel,
    );
    this.root.replaceChildren(
      el('div', { class: 'ros-main' }, figure, controls),
      el('div', { class: 'ros-panels' }, scan, odom),
    );
  }

  // ---- Playing ----

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  pause() {
    this.playing = false;
    this.updateButtons();
    this.announce(`Pausado no passo ${this.view?.step ?? 0}.`);
  }

  async play() {
    if (this.playing) return;
    this.playing = true;
    this.updateButtons();
    await this.loop;
    this.announce(`Rodando: ${this.policySelect.selectedOptions[0]?.textContent} dirige.`);
    this.loop = this.run();
  }

  async run() {
    while (this.playing) {
      if (this.over) {
        this.announce(`Fim do episódio ${this.episode}: ${this.reasonText()}. O próximo começa em 1 s.`);
        await sleep(BETWEEN_EPISODES_MS);
        if (!this.playing) break;
        if (!(await this.call(() => this.session.reset(), true))) break;
        continue;
      }
      const t0 = performance.now();
      if (!(await this.call(() => this.session.step(policyBody(this.policySelect.value)), false))) break;
      const wait = 1000 * stepSeconds(this.env) - (performance.now() - t0);
      if (wait > 0) await sleep(wait);
    }
    this.playing = false;
    this.updateButtons();
  }

  async newEpisode() {
    const wasPlaying = this.playing;
    this.playing = false;
    await this.loop;
    this.loop = null;
    if (await this.call(() => this.session.reset(), true)) this.announce(`Episódio ${this.episode} (semente ${this.view.seed}) pronto.`);
    if (wasPlaying) this.play();
    else this.updateButtons();
  }

  /** One request; false (with the error shown) when it failed. */
  async call(fn, reset) {
    try {
      const view = await fn();
      this.error.hidden = true;
      this.show(view, reset || view.reopened);
      return true;
    } catch (error) {
      this.error.replaceChildren(...errorContent(error));
      this.error.hidden = false;
      return false;
    }
  }

  get over() {
    return Boolean(this.view && (this.view.terminated || this.view.truncated));
  }

  reasonText() {
    return this.view.end_reason ?? (endReason(this.view) || '');
  }

  // ---- Showing ----

  show(view, reset) {
    this.view = view;
    if (reset) this.episode += 1;
    this.root.dataset.step = String(view.step);
    if (view.step > 0) this.root.dataset.started = 'true';
    const t = view.step * stepSeconds(this.env);
    showFrame(this.envView, this.episode, view, `Episódio ${this.episode} (semente ${view.seed}) · passo ${view.step} · t = ${dec(t, 1)} s`);
    this.clock.textContent = `Episódio ${this.episode} · passo ${view.step} · tempo simulado ${dec(t, 1)} s · retorno ${dec(view.return, 3)}`;
    const messages = view.ros2 || {};
    for (const [key, { pre, age, topic }] of this.panels) {
      const msg = messages[key];
      if (msg === null || msg === undefined) {
        pre.textContent =
          key === 'cmd_vel' ? '# nenhuma mensagem ainda: o nó da política publica a primeira no primeiro passo' : '# nenhuma mensagem';
        age.textContent = '';
        continue;
      }
      pre.textContent = prettyJson(inMessageOrder(msg), { digits: 3, comments: topic.comments });
      age.textContent = `(mensagem do passo ${view.step})`;
    }
  }

  updateButtons() {
    this.playButton.replaceChildren(...playLabel(this.playing, 'rodar'));
    this.playButton.dataset.action = this.playing ? 'pause' : 'play';
  }

  announce(text) {
    this.status.textContent = text;
  }
}
