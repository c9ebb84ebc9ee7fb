// The student's name, chosen in the page header: the owner of their jobs and of their progress
// (the server computes the progress; the name only says whose it is). Loaded on every page.

import { api, ApiError, currentUser, setUser } from './api.js';
import { el } from './ui.js';

const MAX_CHARS = 64;

function mount(slot) {
  const label = el('span', { class: 'user-name' });
  const change = el('button', { type: 'button', class: 'user-change' });
  const input = el('input', {
    type: 'text', id: 'user-input', maxlength: MAX_CHARS, autocomplete: 'name',
    placeholder: 'Seu nome', 'aria-label': 'Seu nome, para guardar seus treinos e seu progresso',
  });
  const form = el('form', { class: 'user-form', hidden: true }, input, el('button', { type: 'submit', text: 'OK' }));
  const show = () => {
    const name = currentUser();
    label.textContent = name ? `Olá, ${name}` : 'Sem nome: treinos anônimos';
    change.textContent = name ? 'trocar' : 'escolher nome';
    form.hidden = true;
    change.hidden = false;
  };
  change.addEventListener('click', () => {
    form.hidden = false;
    change.hidden = true;
    input.value = currentUser();
    input.focus();
  });
  form.addEventListener('submit', (event) => {
    event.preventDefault();
    setUser(input.value.trim().slice(0, MAX_CHARS));
    show();
  });
  slot.replaceChildren(label, change, form);
  show();
}

const lesson = document.querySelector('article.lesson[data-slug]');

/** Tells the server the student opened this lesson, or with `read` reached its end (the index's progress). */
async function recordVisit(read = false) {
  if (!lesson || !currentUser()) return;
  try {
    await api('/api/progress/visits', { method: 'POST', body: { slug: lesson.dataset.slug, read } });
  } catch (error) {
    if (!(error instanceof ApiError)) throw error;
    console.warn('progresso não registrado:', error.message);
  }
}

/** A lesson counts as read once its last lines have been on screen, not on opening it. */
function watchTheEnd() {
  if (!lesson) return;
  const end = document.querySelector('.lesson-nav') ?? lesson.lastElementChild;
  if (!end) return;
  const seen = new IntersectionObserver((entries) => {
    if (!entries.some((e) => e.isIntersecting)) return;
    seen.disconnect();
    lesson.dataset.read = 'true';
    recordVisit(true);
  });
  seen.observe(end);
}

const slot = document.getElementById('user-slot');
if (slot) mount(slot);
recordVisit();
watchTheEnd();
window.addEventListener('reforco:user', () => {
  recordVisit(lesson?.dataset.read === 'true');
});
