// The student's progress page (/progresso): the module's 11 items as the server grades them, with
// the certificate once they are all done, and each lesson read or not.

import { api, me } from './api.js';
import { lessonMarks, renderChecklist } from './checklist-view.js';
import { el, errorContent, signInLink } from './ui.js';

const root = document.getElementById('progress-app');

function lessons(progress) {
  return el(
    'section',
    { class: 'lesson-progress', 'aria-labelledby': 'lesson-progress-title' },
    el('h2', { id: 'lesson-progress-title', text: 'As lições' }),
    el('p', { text: `${progress.done} de ${progress.total} lições concluídas (lidas até o fim, com as atividades feitas).` }),
    el(
      'ul',
      { class: 'lesson-progress-list' },
      progress.lessons.map((p) =>
        el(
          'li',
          { class: p.done ? 'done' : '', dataset: { slug: p.slug } },
          el('a', { href: `/lessons/${p.slug}`, text: p.title }),
          el('span', { class: `lesson-status${p.done ? ' done' : ''}`, text: lessonMarks(p) }),
        ),
      ),
    ),
  );
}

async function show() {
  try {
    const who = await me();
    if (!who) {
      root.replaceChildren(el('p', { class: 'empty-state' }, 'O progresso é de cada aluno: entre na sua turma para ver o seu. ', signInLink()));
      return;
    }
    const [checklist, progress] = await Promise.all([api('/api/checklist'), api('/api/progress')]);
    const items = el('section', { class: 'checklist', 'aria-labelledby': 'checklist-title' });
    root.replaceChildren(
      el('p', { class: 'progress-who' }, el('strong', { text: who.student.display_name }), ` · ${who.class.name}`),
      el('h2', { id: 'checklist-title', text: 'O checklist do módulo' }),
      items,
      lessons(progress),
    );
    renderChecklist(items, checklist);
  } catch (error) {
    root.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível ler o seu progresso: ')));
  }
}

show();
