// Lesson 09's checklist widget: the same 11 items as the progress page, for the signed-in student.
// Mounted on `<div class="widget checklist" data-widget="checklist">` (src/course/widget.rs).

import { api } from './api.js';
import { renderChecklist } from './checklist-view.js';
import { el, errorContent } from './ui.js';

export async function mount(root) {
  try {
    renderChecklist(root, await api('/api/checklist'));
  } catch (error) {
    root.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
  }
  root.dataset.started = 'true';
}
