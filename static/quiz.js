// The lesson's quiz widget: an attempt's questions, drawn by the server from the quiz's pool, all
// on one form; graded on the server, then each question marked right or wrong with the right
// option and why. A question about a learning curve shows that recorded curve, without the name
// and explanation the curves widget gives it (they would give the answer away).
// Mounted on `<div class="widget quiz" data-widget="quiz" data-quiz>` (src/course/widget.rs).

import { api, envCatalog } from './api.js';
import { curveChart, recordedCurves } from './curves.js';
import { el, errorContent, fmt, inlineMarkdown } from './ui.js';

let mounted = 0;

export async function mount(root) {
  const quiz = new QuizWidget(root, root.dataset.quiz, `qz${mounted}`);
  mounted += 1;
  await quiz.load();
}

class QuizWidget {
  constructor(root, id, uid) {
    this.root = root;
    this.id = id;
    this.uid = uid;
    this.history = el('div', { class: 'quiz-history' });
    this.body = el('div', { class: 'quiz-body' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.startButton = el('button', { type: 'button', class: 'primary', dataset: { start: '' }, text: 'Começar o quiz', onclick: () => this.start() });
    this.actions = el('p', { class: 'quiz-actions' }, this.startButton);
  }

  showError(error, prefix) {
    this.error.replaceChildren(...errorContent(error, prefix));
    this.error.hidden = false;
  }

  async load() {
    let info;
    try {
      info = await api(`/api/quizzes/${encodeURIComponent(this.id)}`);
    } catch (error) {
      this.root.replaceChildren(this.error);
      this.showError(error);
      return;
    }
    this.info = info;
    this.root.replaceChildren(
      el('h3', { class: 'quiz-title', text: info.title }),
      el('p', { class: 'quiz-intro' }, inlineMarkdown(info.intro)),
      this.history,
      this.body,
      this.error,
      this.actions,
    );
    this.showHistory(info.attempts);
  }

  /** The past attempts: how many, the best, and each one (newest first). */
  showHistory(attempts) {
    const answered = attempts.filter((a) => a.submitted_ms);
    this.startButton.textContent = answered.length ? 'Tentar de novo' : 'Começar o quiz';
    if (!answered.length) {
      this.history.replaceChildren(
        el('p', { class: 'muted', text: `Você ainda não tentou este quiz. Dá para tentar quantas vezes quiser: as ${this.info.ask} perguntas mudam a cada tentativa.` }),
      );
      return;
    }
    const best = answered.reduce((a, b) => (b.correct / b.total > a.correct / a.total ? b : a));
    const passed = answered.some((a) => a.passed);
    this.history.replaceChildren(
      el(
        'p',
        { class: `quiz-summary${passed ? ' passed' : ''}` },
        passed ? el('strong', { text: '✓ Você já passou neste quiz. ' }) : el('strong', { text: 'Ainda não passou. ' }),
        `${answered.length} ${answered.length === 1 ? 'tentativa' : 'tentativas'}; a melhor: ${best.correct} de ${best.total}. Para passar: ${this.info.pass_percent} %.`,
      ),
      el(
        'details',
        { class: 'quiz-attempts' },
        el('summary', { text: 'As suas tentativas' }),
        el(
          'ul',
          {},
          answered.map((a) =>
            el('li', {}, `${fmt.date(a.submitted_ms)}: ${a.correct} de ${a.total} `, el('span', { class: a.passed ? 'good' : 'bad', text: a.passed ? '(passou)' : '(não passou)' })),
          ),
        ),
      ),
    );
  }

  async start() {
    this.error.hidden = true;
    this.startButton.disabled = true;
    try {
      const attempt = await api(`/api/quizzes/${encodeURIComponent(this.id)}/attempts`, { method: 'POST' });
      this.root.dataset.started = 'true';
      await this.showAttempt(attempt);
      this.actions.hidden = true;
      this.form.querySelector('input')?.focus();
    } catch (error) {
      this.showError(error, 'Não foi possível começar: ');
    } finally {
      this.startButton.disabled = false;
    }
  }

  async showAttempt(attempt) {
    const curves = attempt.questions.some((q) => q.curve) ? await recordedCurves().catch(() => []) : [];
    const envs = curves.length ? await envCatalog().catch(() => []) : [];
    const n = attempt.questions.length;
    this.questions = new Map();
    const list = el('ol', { class: 'quiz-questions' });
    attempt.questions.forEach((q, i) => {
      const name = `${this.uid}-a${attempt.attempt_id}-${i}`;
      const options = q.options.map((text, k) => {
        const input = el('input', { type: 'radio', name, value: k, required: true });
        const label = el('label', { class: 'quiz-option' }, input, el('span', { class: 'quiz-option-text' }, inlineMarkdown(text)));
        return { input, label };
      });
      const why = el('div', { class: 'quiz-why', hidden: true });
      const fieldset = el(
        'fieldset',
        { class: 'quiz-question', dataset: { question: q.id } },
        el('legend', {}, el('span', { class: 'quiz-number', text: `Pergunta ${i + 1} de ${n}` }), el('span', { class: 'quiz-prompt' }, inlineMarkdown(q.prompt))),
      );
      const curve = q.curve && curves.find((c) => c.kind === q.curve);
      if (curve) {
        const figure = el('div', { class: 'quiz-curve' });
        fieldset.append(figure);
        curveChart(figure, curve, envs.find((e) => e.id === curve.env));
      }
      fieldset.append(el('div', { class: 'quiz-options' }, options.map((o) => o.label)), why);
      list.append(el('li', {}, fieldset));
      this.questions.set(q.id, { fieldset, options, why, number: i + 1 });
    });
    this.result = el('div', { class: 'quiz-result', tabindex: '-1', hidden: true });
    this.submitButton = el('button', { type: 'submit', class: 'primary', text: 'Enviar respostas' });
    this.form = el('form', { class: 'quiz-form', novalidate: true, 'aria-label': `${this.info.title}: tentativa` }, list, el('p', { class: 'quiz-submit' }, this.submitButton));
    this.form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.submit(attempt.attempt_id);
    });
    this.body.replaceChildren(this.result, this.form);
  }

  async submit(attemptId) {
    this.error.hidden = true;
    const answers = {};
    const missing = [];
    for (const [id, q] of this.questions) {
      const k = q.options.findIndex((o) => o.input.checked);
      if (k < 0) missing.push(q);
      else answers[id] = k;
    }
    if (missing.length) {
      const numbers = missing.map((q) => q.number).join(', ');
      this.error.replaceChildren(`Responda todas as perguntas antes de enviar: ${missing.length === 1 ? `falta a ${numbers}` : `faltam as ${numbers}`}.`);
      this.error.hidden = false;
      missing[0].options[0].input.focus();
      return;
    }
    this.submitButton.disabled = true;
    this.submitButton.textContent = 'Corrigindo…';
    try {
      const graded = await api(`/api/quiz-attempts/${attemptId}/answers`, { method: 'POST', body: { answers } });
      this.showGraded(graded);
    } catch (error) {
      this.showError(error, 'Não foi possível enviar: ');
      this.submitButton.disabled = false;
      this.submitButton.textContent = 'Enviar respostas';
    }
  }

  showGraded(graded) {
    for (const g of graded.questions) {
      const q = this.questions.get(g.id);
      if (!q) continue;
      q.fieldset.classList.add(g.right ? 'right' : 'wrong');
      q.fieldset.querySelector('legend').prepend(el('span', { class: `quiz-mark ${g.right ? 'good' : 'bad'}`, text: g.right ? '✓ Certa' : '✗ Errada' }));
      // Only the chosen option is marked: the sheet is not a key to the next attempt, the lesson's
      // explanation is what to read.
      q.options.forEach((o, k) => {
        o.input.disabled = true;
        if (k !== g.chosen) return;
        o.label.classList.add(g.right ? 'answer' : 'chosen-wrong');
        o.label.append(el('span', { class: `quiz-tag ${g.right ? 'good' : 'bad'}`, text: g.right ? 'sua resposta: certa' : 'sua resposta: errada' }));
      });
      q.why.replaceChildren(el('p', {}, el('strong', { text: 'Por quê: ' }), inlineMarkdown(g.why)));
      q.why.hidden = false;
    }
    this.submitButton.closest('.quiz-submit').remove();
    const percent = graded.total ? graded.correct / graded.total : 0;
    this.result.className = `quiz-result ${graded.passed ? 'passed' : 'failed'}`;
    this.result.replaceChildren(
      el(
        'p',
        {},
        el('strong', { text: `${graded.correct} de ${graded.total} certas (${fmt.pct(percent)}): ${graded.passed ? 'passou ✓' : 'ainda não passou'}.` }),
        ` Para passar: ${this.info.pass_percent} %.`,
        graded.passed ? '' : ' Leia o porquê de cada resposta e tente de novo: as perguntas mudam.',
      ),
    );
    this.result.hidden = false;
    this.result.focus();
    this.actions.hidden = false;
    this.refreshHistory();
  }

  async refreshHistory() {
    try {
      const info = await api(`/api/quizzes/${encodeURIComponent(this.id)}`);
      this.showHistory(info.attempts);
    } catch {
      // The grade is on screen; the summary of attempts can wait for the next visit.
    }
  }
}
