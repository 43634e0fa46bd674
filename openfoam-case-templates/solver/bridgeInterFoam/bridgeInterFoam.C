/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Modified for the bridge project (locally averaged CFD-DEM equations,
    FIFO coupling): derived from interFoam of OpenFOAM v1912.
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Application
    bridgeInterFoam

Description
    interFoam (OpenFOAM v1912, static mesh, laminar or any incompressible
    turbulence model, Euler time scheme) extended with the locally averaged
    equations of coupled CFD-DEM (Zhao & Shan 2013, "model B" pressure
    term), driven step by step by an external DEM driver (bridge):

        ddt(eps) + div(eps U) = 0
        ddt(eps rho U) + div(eps rho phi U) - eps div(mu grad U)
            = -grad(p) - Ksl (U - Us) + fExp + eps rho g
        ddt(eps alpha) + div(eps phi alpha) = 0          (MULES, bounded)

    eps = voidfraction, Ksl [kg/m^3/s] implicit drag coefficient, Us [m/s]
    particle velocity, fExp [N/m^3] explicit force density on the fluid.

    The solver sets up the case, writes C.bin and V.bin (cell centres and
    volumes) to the exchange directory, opens the FIFOs <dir>/to_foam (read)
    and <dir>/from_foam (write), and then loops:
        "step K": read voidfraction.bin Ksl.bin Us.bin fExp.bin, advance one
                  time step of deltaT, write U.bin p.bin p_rgh.bin alpha.bin,
                  answer "done K"
        "stop":   write the OpenFOAM fields of the current time, exit 0
    See PROTOCOL.md.

    In parallel (mpirun -np N bridgeInterFoam -parallel on a case decomposed
    with decomposePar) the master rank alone uses the FIFOs, and every rank
    reads and writes its own cells' .bin files in <dir>/processor<N>.

Usage
    bridgeInterFoam [-case dir] [-exchangeDir dir] [-parallel]

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "CMULES.H"
#include "EulerDdtScheme.H"
#include "gaussConvectionScheme.H"
#include "upwind.H"
#include "immiscibleIncompressibleTwoPhaseMixture.H"
#include "turbulentTransportModel.H"
#include "pimpleControl.H"
#include "bridgeExchange.H"

#include <cmath>
#include <sstream>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace
{

// Index of the first bad value, -1 if none
template<class Check>
Foam::label firstBad(const Foam::scalarField& f, Check ok)
{
    forAll(f, i)
    {
        if (!ok(f[i])) return i;
    }
    return -1;
}

void checkCouplingInput
(
    Foam::bridgeExchange& ex,
    const Foam::scalarField& eps,
    const Foam::scalarField& Ksl,
    const Foam::vectorField& Us,
    const Foam::vectorField& fExp
)
{
    using namespace Foam;

    auto report = [&](const char* what, label i, scalar v)
    {
        std::ostringstream m;
        m.precision(17);
        m << what << " at cell " << i << ": " << v;
        ex.fail(m.str());
    };

    label i = firstBad
    (
        eps,
        [](scalar v){ return std::isfinite(v) && v > 0 && v <= 1; }
    );
    if (i >= 0) report("voidfraction outside 0 < eps <= 1", i, eps[i]);

    i = firstBad(Ksl, [](scalar v){ return std::isfinite(v) && v >= 0; });
    if (i >= 0) report("Ksl negative or not finite", i, Ksl[i]);

    forAll(Us, c)
    {
        for (direction d = 0; d < 3; ++d)
        {
            if (!std::isfinite(Us[c][d])) report("Us not finite", c, Us[c][d]);
            if (!std::isfinite(fExp[c][d]))
            {
                report("fExp not finite", c, fExp[c][d]);
            }
        }
    }
}

} // End anonymous namespace


int main(int argc, char *argv[])
{
    argList::addNote
    (
        "interFoam with the locally averaged CFD-DEM equations (void fraction,"
        " implicit drag, explicit force), stepped through FIFOs by bridge."
    );
    argList::addOption
    (
        "exchangeDir",
        "dir",
        "exchange directory with the FIFOs and .bin files"
        " (default: <case>/exchange)"
    );

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"

    pimpleControl pimple(mesh);

    #include "createFields.H"

    fileName exchangeDir(runTime.path()/"exchange");
    args.readIfPresent("exchangeDir", exchangeDir);
    exchangeDir.expand();
    if (!exchangeDir.isAbsolute())
    {
        exchangeDir = cwd()/exchangeDir;
    }
    bridgeExchange ex(exchangeDir, mesh.nCells());

    // Only the Euler time scheme is implemented (as interFoam's check)
    {
        const char* names[] = {"ddt(alpha)", "ddt(rhoEps,U)", "ddt(voidfraction)"};
        for (const char* n : names)
        {
            const word scheme(mesh.ddtScheme(n));
            if (scheme != fv::EulerDdtScheme<scalar>::typeName)
            {
                FatalErrorInFunction
                    << "Only the Euler ddt scheme is supported, " << n
                    << " uses " << scheme << exit(FatalError);
            }
        }
        const dictionary& alphaControls = mesh.solverDict(alpha1.name());
        if (alphaControls.get<label>("nAlphaSubCycles") != 1)
        {
            FatalErrorInFunction
                << "nAlphaSubCycles must be 1" << exit(FatalError);
        }
    }

    // Initial void fraction: exchangeDir/voidfraction.bin if present
    // (it becomes the old-time level of the first step), else 0/voidfraction
    if (ex.has("voidfraction.bin"))
    {
        Info<< "Initial voidfraction from " << ex.dir()/"voidfraction.bin"
            << endl;
        ex.read("voidfraction.bin", voidfraction.primitiveFieldRef());
        voidfraction.correctBoundaryConditions();
    }
    checkCouplingInput
    (
        ex,
        voidfraction.primitiveField(),
        Ksl.primitiveField(),
        Us.primitiveField(),
        fExp.primitiveField()
    );

    #include "createCouplingFields.H"

    turbulence->validate();

    // Mesh data for the driver, complete before the FIFOs open
    ex.write("C.bin", mesh.C().primitiveField());
    ex.write("V.bin", mesh.V().field());

    Info<< "\nOpening FIFOs in " << ex.dir() << " (" << mesh.nCells()
        << " cells)\n" << endl;
    ex.open();

    label nSteps = 0;

    while (true)
    {
        label k = 0;
        if (ex.next(k) == bridgeExchange::STOP)
        {
            break;
        }

        #include "CourantNo.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << "  exchange step " << k
            << nl << endl;

        // New coupling fields. Written after ++runTime: eps keeps its
        // previous values as the old-time level (ddt(eps)).
        ex.read("voidfraction.bin", voidfraction.primitiveFieldRef());
        ex.read("Ksl.bin", Ksl.primitiveFieldRef());
        ex.read("Us.bin", Us.primitiveFieldRef());
        ex.read("fExp.bin", fExp.primitiveFieldRef());
        checkCouplingInput
        (
            ex,
            voidfraction.primitiveField(),
            Ksl.primitiveField(),
            Us.primitiveField(),
            fExp.primitiveField()
        );
        voidfraction.correctBoundaryConditions();
        Ksl.correctBoundaryConditions();
        Us.correctBoundaryConditions();
        fExp.correctBoundaryConditions();
        epsf = fvc::interpolate(voidfraction);

        // --- Pressure-velocity PIMPLE corrector loop
        while (pimple.loop())
        {
            #include "alphaControls.H"
            #include "alphaEqnEps.H"

            mixture.correct();

            #include "UEqn.H"

            // --- Pressure corrector loop
            while (pimple.correct())
            {
                #include "pEqn.H"
            }

            if (pimple.turbCorr())
            {
                turbulence->correct();
            }
        }

        ex.write("U.bin", U.primitiveField());
        ex.write("p.bin", p.primitiveField());
        ex.write("p_rgh.bin", p_rgh.primitiveField());
        ex.write("alpha.bin", alpha1.primitiveField());

        runTime.write();

        ex.done(k);
        ++nSteps;

        runTime.printExecutionTime(Info);
    }

    if (nSteps > 0 && !runTime.writeTime())
    {
        runTime.writeNow();
    }

    Info<< "stop after " << nSteps << " steps\nEnd\n" << endl;

    return 0;
}


// ************************************************************************* //
