# Generated Protobuf code. protobuf_generate is called here, with IMPORT_DIRS
# set to this folder, so proto/circumplex/v1/x.proto is included as
# "circumplex/v1/x.pb.h" (see TOOLCHAIN notes).
