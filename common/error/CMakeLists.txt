# common/error/: the host side's one error shape (Error, Result<T>, Status),
# header-only and host-only (std::string). common/config and common/host use
# it; it uses nothing of the project (tests/architecture checks it).
add_library(hil_error INTERFACE)
target_link_libraries(hil_error INTERFACE hil_common)
