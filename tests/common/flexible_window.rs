//! The flexible identification window under test, for the GUI tests that open it (included by
//! path): open it and let its first fit end, change one of its options and let it fit again
//! ([`refit!`]), and whether it holds a fit.

use egui_kittest::Harness;
use pfc_workbench::gui::{Command, WorkbenchApp};

/// Opens the window on the harness's scenario and lets its first fit end.
pub(crate) fn open_flexible(harness: &mut Harness<'static, WorkbenchApp>) {
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    crate::common::settle(harness);
}

/// Whether the open window holds a fit.
pub(crate) fn has_fit(harness: &Harness<'static, WorkbenchApp>) -> bool {
    harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit())
        .is_some()
}

/// Sets one of the open window's options (`refit!(harness, band_hz = Some((5.0, 40.0)))`) and
/// lets it fit again.
macro_rules! refit {
    ($harness:expr, $field:ident = $value:expr) => {{
        $harness
            .state_mut()
            .flexible_window_mut()
            .expect("open")
            .$field = $value;
        crate::common::settle(&mut $harness);
    }};
}
pub(crate) use refit;
