"""The crane system for other co-simulation tools: SSP archives, OSP system structures, libcosim.

* :mod:`.ssp`: export the system as an SSP 1.0 archive (:func:`export_ssp`), and run one
  (:class:`SspSystem`);
* :mod:`.osp`: the Open Simulation Platform's ``OspSystemStructure.xml`` (:func:`export_osp`);
* :mod:`.libcosim`: the system run by libcosim (:class:`LibcosimMaster`).
"""
from orchestration.interop.libcosim import LibcosimMaster
from orchestration.interop.osp import OSP_NS, export_osp, system_structure
from orchestration.interop.ssp import NS, SspSystem, export_ssp, resolved_parameters, system_description

__all__ = ["export_ssp", "SspSystem", "system_description", "resolved_parameters", "NS", "export_osp",
           "system_structure", "OSP_NS", "LibcosimMaster"]
