#include "proto/convert/selection_convert.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace shellsmooth {
namespace {

// INVALID_ARGUMENT "<field>[i]: an empty name" for the first empty item of `names`.
absl::Status NoEmptyName(const google::protobuf::RepeatedPtrField<std::string>& names,
                         const std::string& field) {
  for (int i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "]: an empty name"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<ElementSelection> FromProto(const v1::ElementSelection& in,
                                           const std::string& field) {
  const int given = (in.part_ids_size() > 0) + (in.part_names_size() > 0) + (in.sets_size() > 0) +
                    (in.element_ids_size() > 0);
  if (given != 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": give exactly one of part_ids, part_names, sets and element_ids (", given,
        " given)"));
  }
  if (in.part_ids_size() > 0) {
    std::vector<std::string> items;
    items.reserve(static_cast<size_t>(in.part_ids_size()));
    for (int64_t id : in.part_ids()) items.push_back(absl::StrCat(id));
    return PartSelection(std::move(items), absl::StrCat(field, ".part_ids"));
  }
  if (in.part_names_size() > 0) {
    const std::string label = absl::StrCat(field, ".part_names");
    if (absl::Status s = NoEmptyName(in.part_names(), label); !s.ok()) return s;
    return PartSelection(std::vector<std::string>(in.part_names().begin(), in.part_names().end()),
                         label);
  }
  ElementSelection out;
  if (in.sets_size() > 0) {
    out.kind = ElementSelection::Kind::kSets;
    out.label = absl::StrCat(field, ".sets");
    if (absl::Status s = NoEmptyName(in.sets(), out.label); !s.ok()) return s;
    out.sets.assign(in.sets().begin(), in.sets().end());
    return out;
  }
  out.kind = ElementSelection::Kind::kElements;
  out.label = absl::StrCat(field, ".element_ids");
  out.elements.reserve(static_cast<size_t>(in.element_ids_size()));
  for (int64_t id : in.element_ids()) out.elements.push_back({id, 0});
  return out;
}

void ToProto(const ElementSelection& in, v1::ElementSelection* out) {
  out->Clear();
  switch (in.kind) {
    case ElementSelection::Kind::kParts:
      for (const std::string& name : in.part_names) out->add_part_names(name);
      break;
    case ElementSelection::Kind::kSets:
      for (const std::string& name : in.sets) out->add_sets(name);
      break;
    case ElementSelection::Kind::kElements:
      for (const ListedNodeId& id : in.elements) out->add_element_ids(id.id);
      break;
  }
}

}  // namespace shellsmooth
