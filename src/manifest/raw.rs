//! Raw manifest types (serde + schemars). TODO(helper).
