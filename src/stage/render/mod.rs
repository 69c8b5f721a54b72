//! Stage 6b, `render`: sheets and the assembly plan to SVG and PDF bytes. (Temporary stub while
//! the real renderer lands.)

use crate::manifest::{CutterProfile, Tags};
use crate::stage::assembly::AssemblyPlan;
use crate::stage::nest::Sheet;

/// A sheet as SVG.
pub fn sheet_svg(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> String {
    let _ = (cutter, tags);
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {} {}\"/>\n", sheet.width, sheet.height, sheet.width, sheet.height)
}
/// A sheet as PDF.
pub fn sheet_pdf(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> Vec<u8> {
    sheet_svg(sheet, cutter, tags).into_bytes()
}
/// The assembly sheet as SVG.
pub fn assembly_svg(plan: &AssemblyPlan) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\"><title>{}</title></svg>\n", plan.project)
}
/// The assembly sheet as PDF.
pub fn assembly_pdf(plan: &AssemblyPlan) -> Vec<u8> {
    assembly_svg(plan).into_bytes()
}
