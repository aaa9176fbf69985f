#include "tracker/learned/learned_parts.h"

#include "tracker/learned/deepekf.h"
#include "tracker/learned/siamese.h"

namespace skytrack::tracker::learned {

void RegisterLearnedParts() {
  // The order is the registries' order (ListConfigurations, ListParts): siamese first.
  RegisterSiameseParts();
  RegisterDeepEkfParts();
}

}  // namespace skytrack::tracker::learned
