#pragma once
// The learned parts and their configurations, registered in one call: what a program calls before
// it lists or builds configurations that may use them (the command line, the learn tests and
// benchmarks). The parts themselves: siamese.h (`siamese`, `siamese-attn`), deepekf.h (`deepekf`).

namespace skytrack::tracker::learned {

// Registers, in this order, the parts `siamese` and `siamese-attn` and the configurations
// mht-ekf-siamese and mht-ekf-siamese-attn (RegisterSiameseParts), then the part `deepekf` and
// the configurations mht-deepekf-ssd, mht-deepekf-siamese and mht-deepekf-siamese-attn
// (RegisterDeepEkfParts). Idempotent.
void RegisterLearnedParts();

}  // namespace skytrack::tracker::learned
