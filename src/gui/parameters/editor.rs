//! The parameters panel's edit tracker: the [`Editor`] every group draws its controls through,
//! which shows the engine's last refusal beside its slider and notes the gesture (the drag or the
//! typing) an edit belongs to, so that one undo step takes it back. Not a group and not the
//! panel's frame; the floor of the folder, using none of its siblings.

use egui::{Id, Response, Ui};

use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{Flag, Number};
use crate::gui::widgets::{Quantity, Rejection, field_tooltip};

/// Tracks edits and the gesture they belong to.
pub(super) struct Editor<'a> {
    /// The value the engine refused last, shown beside its slider.
    pub(super) rejection: Option<&'a Rejection>,
    /// The control whose drag or typing made the last edit: the gesture an undo step groups.
    pub(super) gesture: Option<Id>,
}

impl Editor<'_> {
    /// Notes the gesture of a control that changed the draft.
    pub(super) fn track(&mut self, response: &Response) {
        if response.changed() && (response.dragged() || response.has_focus()) {
            self.gesture = Some(response.id);
        }
    }

    /// A slider for a quantity of `section`, tracked.
    pub(super) fn quantity<S>(&mut self, ui: &mut Ui, quantity: &Quantity<S>, section: &mut S) {
        if let Some(response) = quantity.ui(ui, section, self.rejection) {
            self.track(&response);
        }
    }

    /// A checkbox for a switch of the scenario, with the schema's doc as its tooltip.
    pub(super) fn flag(
        &mut self,
        ui: &mut Ui,
        flag: &Flag<Scenario>,
        label: &str,
        draft: &mut Scenario,
    ) {
        let response = ui
            .checkbox((flag.get_mut)(draft), label)
            .on_hover_text(field_tooltip(flag.doc, flag.path));
        self.track(&response);
    }

    /// The switch of an optional field (on: the schema's value when switched on) and its
    /// slider while it is on.
    pub(super) fn optional(
        &mut self,
        ui: &mut Ui,
        quantity: &Quantity<Scenario>,
        switch: &str,
        draft: &mut Scenario,
    ) {
        if let Number::Optional(field) = quantity.field {
            let mut on = (field.get)(draft).is_some();
            if ui
                .checkbox(&mut on, switch)
                .on_hover_text(field_tooltip(field.doc, field.path))
                .changed()
            {
                *(field.get_mut)(draft) = on.then_some(field.when_on);
            }
        }
        self.quantity(ui, quantity, draft);
    }
}
