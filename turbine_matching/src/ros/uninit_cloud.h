// The map builder's subscribed cloud type: sensor_msgs/PointCloud2 on the wire (the same MD5,
// datatype and definition: ROS's message traits are templates over the allocator), whose 3 MB
// byte vector roscpp's deserializer resizes WITHOUT zero-filling it before it copies the bytes in
// (std::allocator value-initializes: a 3 MB memset per scan, measured in README "Speed"). Every
// other member (strings, the fields) keeps std::allocator, so they are the usual std types.
//
// The price: an in-process publisher of sensor_msgs::PointCloud2 (a driver loaded as a nodelet
// into the same manager) no longer hands its message over by pointer; roscpp serializes it for
// this subscriber (one copy, no memset), as it does for every publisher in another process.
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace turbine_matching {

/// std::allocator whose construct(p) default-initializes (no zero-fill of the bytes) and which
/// rebinds to itself only for the byte type.
template <typename T>
struct UninitBytesAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = std::conditional_t<std::is_same<U, std::uint8_t>::value,
                                     UninitBytesAllocator<std::uint8_t>, std::allocator<U>>;
  };
  UninitBytesAllocator() = default;
  template <typename U>
  UninitBytesAllocator(const UninitBytesAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

using UninitPointCloud2 = sensor_msgs::PointCloud2_<UninitBytesAllocator<void>>;
static_assert(std::is_same<UninitPointCloud2::_header_type::_frame_id_type, std::string>::value,
              "only the byte vector changes its allocator");

}  // namespace turbine_matching
