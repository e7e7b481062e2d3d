// A list of structs, one per enumerator of a kind enum, each naming its
// enumerator as `kKind`: the sensor models (sensor_models.hpp) and the
// planner's criteria (information_criterion.hpp). Their members are
// templates on the scalar type (double and the planner's dual numbers),
// which cannot be virtual, so a std::tuple of the structs and a dispatch on
// the enum stand where a base class would.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

namespace uavgeo {

namespace detail {
template <typename List, typename Kind, std::size_t N, std::size_t... I>
constexpr bool follows_kinds(const std::array<Kind, N>& kinds, std::index_sequence<I...>) {
  return ((std::tuple_element_t<I, List>::kKind == kinds[I]) && ...);
}

template <typename List, std::size_t I, typename Kind, typename F>
decltype(auto) visit_kind_from(Kind kind, F& f) {
  using Entry = std::tuple_element_t<I, List>;
  if constexpr (I + 1 == std::tuple_size_v<List>) {
    return f(Entry{});  // every kind has an entry (lists_every_kind_in_order)
  } else {
    if (Entry::kKind == kind) return f(Entry{});
    return visit_kind_from<List, I + 1>(kind, f);
  }
}
}  // namespace detail

// List holds one struct per element of `kinds`, in that order; for a
// static_assert next to the list.
template <typename List, typename Kind, std::size_t N>
constexpr bool lists_every_kind_in_order(const std::array<Kind, N>& kinds) {
  return std::tuple_size_v<List> == N && detail::follows_kinds<List>(kinds, std::make_index_sequence<N>{});
}

// f(Entry{}) for the struct of List whose kKind is `kind`.
template <typename List, typename Kind, typename F>
decltype(auto) visit_kind(Kind kind, F&& f) {
  return detail::visit_kind_from<List, 0>(kind, f);
}

}  // namespace uavgeo
